"""Training and checking data for the ANFIS controllers (thesis sec. 7.4): the nonlinear
JSBSim model flown by the classical autopilot (``controllers/classical.json``), its
references excited, its surface commands recorded beside the controller's inputs.

Conventions (stated once):

* A dataset belongs to one controller of :data:`jsbcub.anfis.control.SPECS`. Row ``k`` is
  one control step: ``X[k]`` the controller's inputs (:data:`~jsbcub.anfis.control.FEATURES`,
  SI, rad), ``Y[k]`` the commands of the loops it replaces, per surface, as deltas from
  trim (rad) before those loops' output saturation, ``flight[k]`` the flight it came from,
  ``time_s[k]`` the time in that flight. The inputs are computed by the same
  :class:`~jsbcub.anfis.control.Features` object the flying controller uses, run beside
  the teacher, except the error integrals, which are the teacher PIDs' own integrator
  states (the flying controller keeps its own, with the same anti-windup where it can).
* Flights start at the trim (15 m/s, 150 m unless told), last ``flight_duration_s`` and
  are logged every ``log_every`` control steps (default 6: 40 Hz at dt = 1/240 s).
* Excitation: each excited reference (pitch attitude, bank, sideslip) is a random
  sequence of 3-6 s segments after 1 s at trim: steps (a new level), doublets,
  multisines (four frequencies log-uniform in a band, random phases) and linear chirps,
  the last two faded in and out over 0.5 s. Lateral controllers also get a small
  multisine injected on aileron and rudder (added to the teacher's command, not to the
  target), which moves the states independently of the references; a controller that
  leaves the aileron to the classical roll loop (``lateral_yaw_rudder``) has that loop
  fly half its flights with the roll-rate limit it has under heading hold. Two thirds of
  the flights (at random) fly in MIL-F-8785C low-altitude Dryden turbulence (W20 uniform
  in 5-15.4 m/s, light to moderate).
* Seeds: flight ``k`` of seed ``s`` draws everything from ``default_rng([s, k])``; its
  turbulence seed is ``100000 + 1000 s + k`` (so seeds below 100000 are never used in
  training); the checking flights are ``default_rng([s, 999999])``'s choice. The same seed
  gives the same arrays, bit for bit, and the same file bytes (the ``.npz`` is written with
  fixed zip timestamps).
* Split by flight, not by sample: a flight is wholly in the training set or wholly in the
  checking set (``provenance["train_flights"]``, ``["check_flights"]``).
* Files: ``<name>.npz`` (arrays ``X``, ``Y``, ``flight``, ``time_s``, ``features``,
  ``targets``; read with ``np.load(..., allow_pickle=False)``) and ``<name>.json``
  (provenance: seeds, trim point, excitation of every flight, teacher loops and gains,
  code version, date, the ``.npz``'s SHA-256), both written atomically.
"""

from __future__ import annotations

import bisect
import hashlib
import io
import json
import math
import zipfile
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..autopilot import (
    CHANNELS,
    Autopilot,
    Loop,
    Measurement,
    PitchAttitude,
    RollAttitude,
    SideslipHold,
)
from ..controllers import PID
from ..io import atomic_write, write_json
from .control import CHANNEL_LIMITS, FEATURES, ControllerSpec, Features, get_spec

__all__ = ["Dataset", "Segment", "Waveform", "random_waveform", "recipe", "record_dataset",
           "training_turbulence_seed", "EXCITATION", "DATA_FORMAT"]

DATA_FORMAT = "jsbcub.anfis_dataset"
LEAD_S = 1.0            # time at trim before the excitation starts
FADE_S = 0.5            # fade in/out of multisines and chirps
W20_RANGE_MPS = (5.0, 30 * 0.514444)      # light .. moderate (30 kt)
TURBULENT_FRACTION = 2 / 3                  # of the flights, at random

#: Excitation of each reference signal: the segment kinds with their probabilities and
#: the ranges their parameters are drawn from (rad, s, Hz).
EXCITATION: dict[str, dict[str, Any]] = {
    "theta": {"kinds": {"step": 0.3, "doublet": 0.3, "multisine": 0.25, "chirp": 0.15},
              "step": 0.12, "doublet": (0.03, 0.10), "half_period_s": (0.4, 1.5),
              "multisine": (0.03, 0.08), "freq_hz": (0.1, 2.0), "chirp": (0.03, 0.07)},
    "phi": {"kinds": {"step": 0.3, "doublet": 0.3, "multisine": 0.25, "chirp": 0.15},
            "step": 0.45, "doublet": (0.10, 0.30), "half_period_s": (0.8, 2.5),
            "multisine": (0.10, 0.30), "freq_hz": (0.05, 0.8), "chirp": (0.10, 0.25)},
    "beta": {"kinds": {"zero": 0.4, "step": 0.35, "doublet": 0.25},
             "step": 0.05, "doublet": (0.02, 0.05), "half_period_s": (0.8, 2.0)},
    # injected on the surfaces (ControllerSpec.inject), added to the teacher's command
    "aileron": {"kinds": {"multisine": 1.0}, "multisine": (0.02, 0.05),
                "freq_hz": (0.2, 3.0)},
    "rudder": {"kinds": {"multisine": 1.0}, "multisine": (0.03, 0.08),
               "freq_hz": (0.2, 3.0)},
}
_KINDS = ("zero", "step", "doublet", "multisine", "chirp")


def recipe(name: str) -> dict[str, Any]:
    """What a dataset of controller ``name`` is made of besides its seed and size: the
    spec's teacher, replaced loops, inputs, targets, excited and injected signals and the
    excitation ranges (a recorded file is reused only if its recipe is this one)."""
    spec = get_spec(name)
    return json.loads(json.dumps({
        "format_version": 1, "teacher_loops": list(spec.teacher_loops),
        "replaces": list(spec.replaces),
        "features": {n: FEATURES[n] for n in spec.features},
        "targets": list(spec.channels), "excite": list(spec.excite),
        "outer_integrals": [o.outer_integral for o in spec.outputs],
        "inject": list(spec.inject), "both_roll_modes": spec.both_roll_modes,
        "ranges": {s: EXCITATION[s] for s in (*spec.excite, *spec.inject)},
        "lead_s": LEAD_S, "fade_s": FADE_S, "w20_range_mps": list(W20_RANGE_MPS),
        "turbulent_fraction": TURBULENT_FRACTION}))


def training_turbulence_seed(seed: int, flight: int) -> int:
    """The turbulence seed of training flight ``flight`` of data seed ``seed``."""
    return 100_000 + 1000 * int(seed) + int(flight)


# -- excitation --------------------------------------------------------------------------
@dataclass(frozen=True)
class Segment:
    """One piece of a reference excitation, relative to the trim value (rad)."""

    kind: str
    start_s: float
    duration_s: float
    amplitude: float = 0.0
    half_period_s: float = 0.0
    freqs_hz: tuple[float, ...] = ()
    phases_rad: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        if self.kind not in _KINDS:
            raise ValueError(f"segment kind {self.kind!r}; valid: {', '.join(_KINDS)}")

    def value(self, t: float) -> float:
        tau = t - self.start_s
        k = self.kind
        if k == "zero":
            return 0.0
        if k == "step":
            return self.amplitude
        if k == "doublet":
            h = self.half_period_s
            return self.amplitude if tau < h else -self.amplitude if tau < 2 * h else 0.0
        fade = min(1.0, tau / FADE_S, (self.duration_s - tau) / FADE_S)
        if k == "multisine":
            s = sum(math.sin(2 * math.pi * f * tau + ph)
                    for f, ph in zip(self.freqs_hz, self.phases_rad, strict=True))
            return self.amplitude * fade * s / len(self.freqs_hz)
        f0, f1 = self.freqs_hz
        return self.amplitude * fade * math.sin(
            2 * math.pi * (f0 * tau + (f1 - f0) * tau * tau / (2 * self.duration_s)))

    def describe(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind, "start_s": self.start_s,
                             "duration_s": self.duration_s}
        if self.kind != "zero":
            d["amplitude"] = self.amplitude
        if self.kind == "doublet":
            d["half_period_s"] = self.half_period_s
        if self.kind in ("multisine", "chirp"):
            d["freqs_hz"] = list(self.freqs_hz)
        if self.kind == "multisine":
            d["phases_rad"] = list(self.phases_rad)
        return d


@dataclass(frozen=True)
class Waveform:
    """Contiguous segments; zero before the first and after the last."""

    segments: tuple[Segment, ...]
    _starts: list[float] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_starts", [s.start_s for s in self.segments])

    def __call__(self, t: float) -> float:
        i = bisect.bisect_right(self._starts, t) - 1
        if i < 0:
            return 0.0
        s = self.segments[i]
        return s.value(t) if t < s.start_s + s.duration_s else 0.0

    def describe(self) -> list[dict[str, Any]]:
        return [s.describe() for s in self.segments]


def random_waveform(rng: np.random.Generator, signal: str, duration_s: float,
                    lead_s: float = LEAD_S) -> Waveform:
    """A random excitation of reference ``signal`` (a key of :data:`EXCITATION`) over
    ``duration_s``: ``lead_s`` at trim, then 3-6 s segments (module docstring)."""
    if signal not in EXCITATION:
        raise ValueError(f"no excitation for signal {signal!r}; valid: "
                         f"{', '.join(EXCITATION)}")
    ex = EXCITATION[signal]
    kinds = list(ex["kinds"])
    probs = np.array([ex["kinds"][k] for k in kinds])
    segs: list[Segment] = []
    t = lead_s
    while t < duration_s - 1e-9:
        dur = min(float(rng.uniform(3.0, 6.0)), duration_s - t)
        kind = kinds[int(rng.choice(len(kinds), p=probs / probs.sum()))]
        sign = 1.0 if rng.random() < 0.5 else -1.0
        if kind == "zero":
            seg = Segment("zero", t, dur)
        elif kind == "step":
            seg = Segment("step", t, dur, float(rng.uniform(-ex["step"], ex["step"])))
        elif kind == "doublet":
            h = float(rng.uniform(*ex["half_period_s"]))
            seg = Segment("doublet", t, dur, sign * float(rng.uniform(*ex["doublet"])),
                          half_period_s=min(h, dur / 2))
        elif kind == "multisine":
            lo, hi = np.log(ex["freq_hz"])
            f = np.sort(np.exp(rng.uniform(lo, hi, 4)))
            ph = rng.uniform(0.0, 2 * math.pi, 4)
            seg = Segment("multisine", t, dur, float(rng.uniform(*ex["multisine"])),
                          freqs_hz=tuple(float(x) for x in f),
                          phases_rad=tuple(float(x) for x in ph))
        else:
            f1 = float(rng.uniform(0.5, 1.0) * ex["freq_hz"][1])
            seg = Segment("chirp", t, dur, sign * float(rng.uniform(*ex["chirp"])),
                          freqs_hz=(float(ex["freq_hz"][0]), f1))
        segs.append(seg)
        t += dur
    return Waveform(tuple(segs))


# -- the dataset ---------------------------------------------------------------------------
@dataclass
class Dataset:
    """Recorded inputs and teacher commands of one controller (module docstring)."""

    X: np.ndarray
    Y: np.ndarray
    flight: np.ndarray
    time_s: np.ndarray
    features: tuple[str, ...]
    targets: tuple[str, ...]
    provenance: dict[str, Any]

    def __post_init__(self) -> None:
        for k in ("controller", "train_flights", "check_flights"):
            if k not in self.provenance:
                raise ValueError(f"dataset provenance lacks {k!r}")
        n = self.X.shape[0]
        if self.X.shape != (n, len(self.features)) or self.Y.shape != (n, len(self.targets)):
            raise ValueError(f"dataset arrays do not match its columns: X {self.X.shape}, "
                             f"Y {self.Y.shape}, features {self.features}, targets "
                             f"{self.targets}")
        if self.flight.shape != (n,) or self.time_s.shape != (n,):
            raise ValueError("flight and time_s must have one entry per row")
        tr, ck = set(self.train_flights), set(self.check_flights)
        if tr & ck:
            raise ValueError(f"flights {sorted(tr & ck)} are in both the training and "
                             "the checking set")
        unknown = set(np.unique(self.flight).tolist()) - tr - ck
        if unknown:
            raise ValueError(f"flights {sorted(unknown)} are in neither set")

    @property
    def name(self) -> str:
        return str(self.provenance["controller"])

    @property
    def train_flights(self) -> list[int]:
        return list(self.provenance["train_flights"])

    @property
    def check_flights(self) -> list[int]:
        return list(self.provenance["check_flights"])

    def rows(self, split: str) -> np.ndarray:
        """Boolean row mask of ``"train"``, ``"check"`` or ``"all"``."""
        if split == "all":
            return np.ones(self.flight.shape, bool)
        if split not in ("train", "check"):
            raise ValueError(f"split {split!r}; valid: train, check, all")
        return np.isin(self.flight, self.train_flights if split == "train"
                       else self.check_flights)

    def arrays(self, split: str, inputs: Sequence[str], target: str
               ) -> tuple[np.ndarray, np.ndarray]:
        """``(X, y)`` of a split with the given input columns and one target column."""
        for n in inputs:
            if n not in self.features:
                raise ValueError(f"dataset {self.name!r} has no input {n!r}; it has: "
                                 f"{', '.join(self.features)}")
        if target not in self.targets:
            raise ValueError(f"dataset {self.name!r} has no target {target!r}; it has: "
                             f"{', '.join(self.targets)}")
        m = self.rows(split)
        cols = [self.features.index(n) for n in inputs]
        return self.X[m][:, cols], self.Y[m, self.targets.index(target)]

    # -- files ------------------------------------------------------------------------------
    def save(self, path: Path | str) -> Path:
        """Write ``path`` (.npz) and its provenance beside it (.json), atomically; the
        .npz bytes depend on the data only."""
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"dataset path must end in .npz, got {path}")
        arrays = {"X": self.X, "Y": self.Y, "flight": self.flight, "time_s": self.time_s,
                  "features": np.array(self.features, dtype=str),
                  "targets": np.array(self.targets, dtype=str)}
        atomic_write(path, lambda fh: _write_npz(fh, arrays), binary=True)
        prov = dict(self.provenance)
        prov["npz"] = path.name
        prov["npz_sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()
        write_json(path.with_suffix(".json"), prov)
        self.provenance = prov
        return path

    @classmethod
    def load(cls, path: Path | str) -> Dataset:
        """Read a dataset written by :meth:`save` (no pickle), checking that the arrays,
        their provenance and its hash agree."""
        path = Path(path)
        meta = path.with_suffix(".json")
        for p in (path, meta):
            if not p.is_file():
                raise FileNotFoundError(f"dataset file not found: {p}")
        prov = json.loads(meta.read_text())
        if not isinstance(prov, dict) or prov.get("format") != DATA_FORMAT:
            raise ValueError(f"{meta}: not a {DATA_FORMAT} provenance file")
        sha = hashlib.sha256(path.read_bytes()).hexdigest()
        if prov.get("npz_sha256") != sha:
            raise ValueError(f"{path}: SHA-256 {sha[:12]}... does not match its provenance "
                             f"({str(prov.get('npz_sha256'))[:12]}...); re-record it")
        with np.load(path, allow_pickle=False) as z:
            missing = {"X", "Y", "flight", "time_s", "features", "targets"} - set(z.files)
            if missing:
                raise ValueError(f"{path}: missing arrays {', '.join(sorted(missing))}")
            ds = cls(X=z["X"], Y=z["Y"], flight=z["flight"], time_s=z["time_s"],
                     features=tuple(str(s) for s in z["features"]),
                     targets=tuple(str(s) for s in z["targets"]), provenance=prov)
        if list(ds.features) != prov.get("features") or list(ds.targets) != prov.get(
                "targets"):
            raise ValueError(f"{path}: columns differ from those in {meta.name}")
        return ds


def _write_npz(fh: Any, arrays: Mapping[str, np.ndarray]) -> None:
    """An .npz that np.load reads, with fixed timestamps so equal data give equal bytes."""
    with zipfile.ZipFile(fh, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for k, a in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(a), allow_pickle=False)
            info = zipfile.ZipInfo(f"{k}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            zf.writestr(info, buf.getvalue())


# -- recording -----------------------------------------------------------------------------
def _tap(pid: PID) -> PID:
    """Instrument a teacher PID (recording only): after each update ``pid.tap`` holds the
    integrator state the update used, the output before saturation and after."""
    update = pid.update

    def tapped(reference: float, measurement: float, dt: float) -> float:
        i0 = pid.integral
        u = update(reference, measurement, dt)
        v = pid.kp * (pid.b * reference - measurement) + pid.ki * i0 + pid.kd * pid.d_state
        pid.tap = {"integral": i0, "v": v, "u": u}
        return u

    pid.update = tapped
    pid.tap = {"integral": 0.0, "v": 0.0, "u": 0.0}
    return pid


# the teacher PID holding each integral input: loop name -> attribute
_INTEGRATORS = {"int_e_theta": ("pitch_attitude_pid", "pid"),
                "int_e_phi": ("roll_attitude", "outer"),
                "int_e_beta": ("sideslip_hold", "pid")}


def _unsaturated(lp: Loop, m: Measurement, delta: float) -> float:
    """A teacher loop's command before its output saturation (the loop's own limit)."""
    if isinstance(lp, PitchAttitude | SideslipHold):
        return delta - lp.pid.tap["u"] + lp.pid.tap["v"]
    if isinstance(lp, RollAttitude):
        return lp.k_p * (lp.outer.last_output - m.p)
    return delta    # the yaw damper's washout (limit 0.35 rad, not reached in the data)


class _Recorder:
    """The teacher autopilot with the controller's input layer run beside it: the loop set
    of a recording flight of the kernel (:func:`jsbcub.kernel.run_flight`). Each update
    leaves in :attr:`sample` the controller's inputs and the replaced loops' commands
    before saturation, which :class:`_Samples` logs. The integral inputs are the teacher
    PIDs' integrator states."""

    def __init__(self, teacher: Autopilot, spec: ControllerSpec, features: Features,
                 inject: Mapping[str, Waveform] | None = None) -> None:
        self.loops = teacher.loops
        self.inject = dict(inject or {})
        self.replaced = [n in spec.replaces for n in spec.teacher_loops]
        self.channels = spec.channels
        self.names = spec.features
        self.features = features
        by_name = dict(zip(spec.teacher_loops, self.loops, strict=True))
        self.integrators = {}
        for k, (loop, attr) in _INTEGRATORS.items():
            if k in self.names:
                if loop not in by_name:
                    raise ValueError(f"controller {spec.name!r} uses {k} but its teacher "
                                     f"has no {loop} loop")
                self.integrators[k] = _tap(getattr(by_name[loop], attr))
        for lp in self.loops:
            if isinstance(lp, PitchAttitude | SideslipHold) and not hasattr(lp.pid, "tap"):
                _tap(lp.pid)
        self.reset()

    def reset(self) -> None:
        for lp in self.loops:
            lp.reset()
        self.features.reset()
        self.k = 0
        self.sample: tuple[dict[str, float], dict[str, float]] = ({}, {})

    def update(self, m: Measurement, refs: Mapping[str, float], dt: float) -> list[float]:
        r = dict(refs)
        cmd = dict.fromkeys(CHANNELS, 0.0)
        target = dict.fromkeys(self.channels, 0.0)
        for lp, rep in zip(self.loops, self.replaced, strict=True):
            if rep:
                before = {c: cmd[c] for c in self.channels}
                lp.step(m, r, cmd, dt)
                for c in self.channels:
                    if cmd[c] != before[c]:
                        target[c] += _unsaturated(lp, m, cmd[c] - before[c])
            else:
                lp.step(m, r, cmd, dt)
        for c, w in self.inject.items():
            cmd[c] += w(self.k * dt)
        f = self.features.update(m, r, dt)
        for k, pid in self.integrators.items():
            f[k] = pid.tap["integral"]
        self.features.integrate(dt)
        self.sample = (f, target)
        self.k += 1
        self.last_refs = r
        return [cmd[c] for c in CHANNELS]


class _Samples:
    """The kernel logger of a recording flight: every `every` steps, before the step, the
    :class:`_Recorder`'s inputs (:attr:`x`) and targets (:attr:`y`) at time :attr:`t`,
    and per surface the number of targets beyond its limit (:attr:`saturated`)."""

    phase = "before"

    def __init__(self, recorder: _Recorder, every: int) -> None:
        self.recorder, self.every = recorder, every
        self.saturated = dict.fromkeys(recorder.channels, 0)

    def start(self, flight: Any) -> Callable[[int, np.ndarray, Any], None]:
        self.t: list[float] = []
        self.x: list[list[float]] = []
        self.y: list[list[float]] = []
        rec, names, channels = self.recorder, self.recorder.names, self.recorder.channels
        every, dt, sat = self.every, flight.plant.dt, self.saturated

        def record(row: int, x: np.ndarray, refs: Any) -> None:
            f, target = rec.sample
            self.t.append(row * every * dt)           # the step's time (i - 1) dt
            self.x.append([f[n] for n in names])
            self.y.append([target[c] for c in channels])
            for c in channels:
                sat[c] += int(abs(target[c]) > CHANNEL_LIMITS[c])
        return record

    def finish(self, rows: int) -> _Samples:
        return self


def _feature_params(gains: Mapping[str, Any]) -> dict[str, float]:
    """:data:`~jsbcub.anfis.control.FEATURE_PARAMS` from the teacher's loops: set-point
    weight and derivative filter of the pitch PID, washout of the yaw damper, and the
    back-calculation gains 1/(Ki Tt) of the pitch PID and the sideslip PI. The roll loop's
    anti-windup acts on its roll-rate command, which the controller does not have, and its
    Ki (0.045) is too small for windup to matter: 0 there."""
    from ..loops import LOOP_BUILDERS

    class _Trim:        # the builders read only these
        theta_rad, airspeed_mps = 0.0, 15.0

    pitch = LOOP_BUILDERS["pitch_attitude_pid"](gains, _Trim).pid
    side = LOOP_BUILDERS["sideslip_hold"](gains, _Trim).pid
    yaw = gains["yaw_damper"]
    return {"b_theta": pitch.b, "n_derivative_radps": pitch.n,
            "washout_cutoff_radps": float(yaw["cutoff"]),
            "aw_int_e_theta": 1.0 / (pitch.ki * pitch.tt),
            "aw_int_e_phi": 0.0, "aw_int_e_beta": 1.0 / (side.ki * side.tt)}


def _integral_gains(gains: Mapping[str, Any]) -> dict[str, float]:
    """d(command)/d(integral) of the teacher loops, unsaturated (for outer integrators)."""
    ra = gains["roll_attitude"]
    return {"int_e_theta": float(gains["pitch_attitude_pid"]["ki"]),
            "int_e_phi": float(ra["k_p"] * ra["ki_phi"]),
            "int_e_beta": float(gains["heading_hold"]["ki_beta"])}


def _teacher_gains(spec: ControllerSpec, gains: Mapping[str, Any]) -> dict[str, Any]:
    out = {k: dict(gains[k]) for k in spec.teacher_loops if k in gains}
    if "sideslip_hold" in spec.teacher_loops:      # its gains live under heading_hold
        out["sideslip_hold"] = {"kp": gains["heading_hold"]["k_beta"],
                                "ki": gains["heading_hold"]["ki_beta"],
                                "from": "heading_hold.k_beta, heading_hold.ki_beta"}
    return out


def _n_check(spec: ControllerSpec, n_flights: int) -> int:
    return max(1, int(round(n_flights * spec.n_check / spec.n_flights)))


def record_dataset(name: str, seed: int = 1, *, n_flights: int | None = None,
                   flight_duration_s: float | None = None, airspeed_mps: float = 15.0,
                   altitude_m: float = 150.0, log_every: int = 6,
                   progress: Callable[[str], None] | None = None,
                   aircraft: str = "j3cub") -> Dataset:
    """Fly the teacher of controller ``name`` ``n_flights`` times with excited references
    (module docstring) and return the recorded :class:`Dataset` (not saved). `aircraft`:
    the aircraft flown; its teacher is its own classical design
    (:func:`jsbcub.loops.classical_gains_for`), and the provenance names both (the key
    ``aircraft`` is absent for j3cub)."""
    from ..environment import Environment
    from ..kernel import offset_references, run_flight, start_at
    from ..loops import build_autopilot, classical_gains_for, load_gains
    from ..provenance import provenance
    from ..sim import Simulator
    from ..trim import trim

    spec = get_spec(name)
    n_flights = spec.n_flights if n_flights is None else n_flights
    duration = spec.flight_duration_s if flight_duration_s is None else flight_duration_s
    if isinstance(n_flights, bool) or not isinstance(n_flights, int) \
            or not 2 <= n_flights <= 1000:
        raise ValueError(f"n_flights = {n_flights!r} must be an integer >= 2 (at least one "
                         "training and one checking flight); valid: 2..1000")
    if not (isinstance(duration, int | float) and math.isfinite(duration)
            and LEAD_S + 1.0 < duration <= 3600.0):
        raise ValueError(f"flight_duration_s = {duration!r} must exceed {LEAD_S + 1.0} s; "
                         f"valid: ({LEAD_S + 1.0:g}, 3600] s")
    if isinstance(log_every, bool) or not isinstance(log_every, int) or log_every < 1:
        raise ValueError(f"log_every = {log_every!r} must be an integer >= 1")
    gset = classical_gains_for(aircraft)
    gains = load_gains(gset)
    fparams = _feature_params(gains)
    n_check = _n_check(spec, n_flights)
    check = sorted(int(i) for i in np.random.default_rng([seed, 999_999]).choice(
        n_flights, n_check, replace=False))
    xs, ys, fl, ts, flights = [], [], [], [], []
    tr = None
    for k in range(n_flights):
        rng = np.random.default_rng([seed, k])
        waves = {s: random_waveform(rng, s, duration) for s in spec.excite}
        inject = {c: random_waveform(rng, c, duration) for c in spec.inject}
        p_limit = None
        if spec.both_roll_modes and rng.random() < 0.5:
            p_limit = float(gains["heading_hold"]["roll_rate_limit"])
        turb = None
        if rng.random() < TURBULENT_FRACTION:
            turb = {"model": "dryden", "w20_mps": float(rng.uniform(*W20_RANGE_MPS)),
                    "seed": training_turbulence_seed(seed, k)}
        sim = Simulator(aircraft=aircraft)
        tr = trim(sim, airspeed=airspeed_mps, altitude=altitude_m)
        start_at(sim, tr.state, tr.inputs)
        teacher = build_autopilot(list(spec.teacher_loops), gset, tr)
        if p_limit is not None:          # the roll loop as heading hold flies it
            for lp in teacher.loops:
                if isinstance(lp, RollAttitude):
                    lp.outer.lo, lp.outer.hi = -p_limit, p_limit
        rec = _Recorder(teacher, spec, Features(tr.theta_rad, **fparams), inject)
        base = {"theta": tr.theta_rad, "altitude": altitude_m, "airspeed": airspeed_mps,
                "heading": 0.0, "phi": 0.0, "beta": 0.0, "gamma": 0.0}
        env = Environment.from_dict({"turbulence": turb}) if turb else None
        log = run_flight(sim, int(round(duration / sim.dt)), loops=rec,
                         references=offset_references(base, waves.items()),
                         environment=env, logger=_Samples(rec, log_every)).log
        xs.append(np.array(log.x))
        ys.append(np.array(log.y))
        ts.append(np.array(log.t))
        fl.append(np.full(len(log.t), k, dtype=np.int64))
        flights.append({"id": k, "split": "check" if k in check else "train",
                        "n_samples": len(log.t),
                        "samples_beyond_limit": dict(log.saturated),
                        "excitation": {s: w.describe() for s, w in waves.items()},
                        "injection": {c: w.describe() for c, w in inject.items()},
                        "turbulence": turb, "roll_rate_limit_radps": p_limit})
        if progress:
            tdesc = f"W20 {turb['w20_mps']:.1f} m/s seed {turb['seed']}" if turb else "none"
            progress(f"flight {k + 1}/{n_flights} ({flights[-1]['split']}): "
                     f"{len(log.t)} samples, turbulence {tdesc}")
    assert tr is not None
    prov = {
        "format": DATA_FORMAT, "format_version": 1, "controller": name,
        "description": spec.description, "seed": seed, "n_flights": n_flights,
        "flight_duration_s": float(duration), "dt_s": sim.dt, "log_every": log_every,
        "features": list(spec.features), "targets": list(spec.channels),
        "feature_params": fparams, "integral_gains": _integral_gains(gains),
        "recipe": recipe(name),
        "trim": {"airspeed_mps": airspeed_mps, "altitude_m": altitude_m,
                 "alpha_rad": tr.alpha_rad, "theta_rad": tr.theta_rad,
                 "throttle": tr.throttle, "elevator_rad": tr.elevator_rad,
                 "aileron_rad": tr.aileron_rad, "rudder_rad": tr.rudder_rad},
        "teacher": {"loops": list(spec.teacher_loops), "replaced": list(spec.replaces),
                    "gains_file": f"controllers/{gset}.json",
                    "gains": _teacher_gains(spec, gains)},
        "excitation": {"signals": list(spec.excite), "injected_on": list(spec.inject),
                       "ranges": {s: EXCITATION[s] for s in (*spec.excite, *spec.inject)},
                       "lead_s": LEAD_S, "fade_s": FADE_S,
                       "turbulence": "Dryden (MIL-F-8785C low altitude) on a random "
                                     f"{TURBULENT_FRACTION:.3g} of the flights, W20 uniform "
                                     f"in {W20_RANGE_MPS} m/s"},
        "split": "by flight", "train_flights": [k for k in range(n_flights) if k not in check],
        "check_flights": check, "flights": flights,
        "provenance": provenance(seeds={"data": seed}),    # the volatile part: when, by what
    }
    if aircraft != "j3cub":
        prov["aircraft"] = aircraft
    return Dataset(X=np.concatenate(xs), Y=np.concatenate(ys), flight=np.concatenate(fl),
                   time_s=np.concatenate(ts), features=spec.features, targets=spec.channels,
                   provenance=prov)
