"""One declared schema per kind of input file, checked before any work starts.

Every file jsbcub reads is validated here (pydantic v2, strict) and only then turned into the
library's own objects: unknown keys, missing required keys, wrong types (a string ``"15"``
where a number is expected), non-finite numbers (NaN, inf) and values outside a physical
range are refused with one line

    <file>: <key.path>: <what is wrong>; valid: <what is valid>

raised as :class:`jsbcub.errors.InputError` (exit code 2 from the command line).

=====================================  ====================================================
file kind                              model
=====================================  ====================================================
scenario TOML                          :class:`ScenarioFile`
gain files (classical.json, ...)       :class:`GainFile`
tuned controller JSON                  :class:`TunedFile`
controllers/pitch_schedule.json        :class:`ScheduleFile`
ANFIS controller JSON (+ its models)   :class:`AnfisControllerFile`, :class:`AnfisModelDoc`
fuzzy PID rule base                    :class:`FuzzyRulesFile`
aircraft coefficients.toml             :class:`CoefficientsFile`
GA checkpoint                          :class:`CheckpointFile`
=====================================  ====================================================

Ranges are physical (SI, radians), so that a value that would make a run meaningless, hang
or exhaust memory (``duration_s = 1e6``, a gain of 1e308, a wind of 1e5 m/s) is refused
at load; :data:`LIMITS` states them.
"""

from __future__ import annotations

import math
import re
import tomllib
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal, TypeVar

import annotated_types as at
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from pydantic.fields import FieldInfo

from .errors import InputError

__all__ = ["LIMITS", "validate", "read_json", "read_toml", "format_error", "ScenarioFile",
           "EnvironmentTable", "GainFile", "TunedFile", "ScheduleFile", "AnfisControllerFile",
           "AnfisModelDoc", "FuzzyRulesFile", "CoefficientsFile", "CheckpointFile",
           "SLUG_PATTERN", "check_slug", "GAIN_KEYS", "unique_keys"]

LIMITS: Mapping[str, Any] = {
    # the trim's envelope, the same on the command line (jsbcub.cli.args) and in the trim
    "airspeed_mps": (0.0, 100.0),
    "altitude_m": (-100.0, 5000.0),
    "duration_s": 3600.0,
    "gain_abs": 1e4,
    "wind_mps": 40.0,
    "seed": 2**32 - 1,
    "list_len": 10_000,
    "file_bytes": 64 * 2**20,
}
"""The bounds every schema uses: trim airspeed and altitude, flight duration (s), absolute
value of any controller gain, wind and gust speeds (m/s), seeds, list lengths, and the
largest input file read (bytes)."""

SLUG_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$"
_SLUG_VALID = ("a file-name-like name: 1-64 letters, digits, '.', '_' or '-', starting with "
               "a letter or digit (no '/', no '..')")


# -- building blocks ---------------------------------------------------------------------------
class Strict(BaseModel):
    """Strict types, finite numbers, unknown keys refused."""

    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False,
                              frozen=False, populate_by_name=False)


class Loose(BaseModel):
    """Free metadata (provenance, notes): any JSON value, finite numbers."""

    model_config = ConfigDict(extra="allow", strict=True, allow_inf_nan=False)


def _num(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
         hi_open: bool = False, unit: str = "") -> Any:
    """A finite float in [lo, hi] (open ends if asked), described for error messages."""
    kw: dict[str, float] = {}
    if lo is not None:
        kw["gt" if lo_open else "ge"] = lo
    if hi is not None:
        kw["lt" if hi_open else "le"] = hi
    left = "(" if lo_open else "["
    right = ")" if hi_open else "]"
    rng = (f"{left}{_g(lo)}, {_g(hi)}{right}" if lo is not None and hi is not None else
           f"{'>' if lo_open else '>='} {_g(lo)}" if lo is not None else
           f"{'<' if hi_open else '<='} {_g(hi)}" if hi is not None else "")
    desc = "a finite number" + (f" in {rng}" if rng and lo is not None and hi is not None
                                else f" {rng}" if rng else "") + (f" {unit}" if unit else "")
    return Annotated[float, Field(description=desc, **kw)]


def _int(lo: int | None = None, hi: int | None = None) -> Any:
    kw: dict[str, int] = {}
    if lo is not None:
        kw["ge"] = lo
    if hi is not None:
        kw["le"] = hi
    desc = "an integer" + (f" in [{lo}, {hi}]" if lo is not None and hi is not None else
                           f" >= {lo}" if lo is not None else "")
    return Annotated[int, Field(description=desc, **kw)]


def _g(v: float | None) -> str:
    return "" if v is None else f"{v:g}"


def _text(max_len: int = 2000) -> Any:
    return Annotated[str, Field(max_length=max_len, description=f"a string of at most "
                                                                f"{max_len} characters")]


GAIN = _num(-LIMITS["gain_abs"], LIMITS["gain_abs"])
ANGLE = _num(-2 * math.pi, 2 * math.pi, unit="rad")
TIME = _num(0.0, LIMITS["duration_s"], unit="s")
SPEED = _num(0.0, LIMITS["wind_mps"], unit="m/s")
SEED = _int(0, LIMITS["seed"])
Slug = Annotated[str, Field(pattern=SLUG_PATTERN, description=_SLUG_VALID)]


def check_slug(name: str, what: str = "name") -> str:
    """`name` if it is a safe file-name-like slug (:data:`SLUG_PATTERN`), else InputError."""
    if not isinstance(name, str) or not re.fullmatch(SLUG_PATTERN, name):
        raise InputError(f"{what} {name!r} is not allowed; valid: {_SLUG_VALID}")
    return name


# -- scenario TOML -------------------------------------------------------------------------------
SIGNAL = Literal["theta", "altitude", "airspeed", "heading", "phi", "beta", "gamma"]
_SIGNAL_RANGE = {"theta": 0.5 * math.pi, "gamma": 0.5 * math.pi, "phi": 0.5 * math.pi,
                 "beta": 0.5, "heading": 4 * math.pi, "altitude": 3000.0, "airspeed": 32.0}
"""Largest |value| of a command on each signal (rad, m, m/s)."""


class TrimTable(Strict):
    airspeed_mps: _num(*LIMITS["airspeed_mps"], unit="m/s") = 15.0
    altitude_m: _num(*LIMITS["altitude_m"], unit="m") = 150.0


class InitialTable(Strict):
    altitude_m: _num(-1000.0, 1000.0, unit="m") = 0.0
    airspeed_mps: _num(-10.0, 20.0, unit="m/s") = 0.0
    theta_rad: _num(-0.5 * math.pi, 0.5 * math.pi, unit="rad") = 0.0
    phi_rad: _num(-0.5 * math.pi, 0.5 * math.pi, unit="rad") = 0.0
    psi_rad: ANGLE = 0.0
    beta_rad: _num(-0.5, 0.5, unit="rad") = 0.0
    eigenvector: Literal["dutch_roll"] | None = None
    amplitude: _num(0.0, 10.0, unit="m/s") = 1.0


LoopName = Annotated[str, Field(max_length=80, description="a loop of the registry "
                                "jsbcub.loops (LOOP_BUILDERS, or <family>:<name> such as "
                                "anfis:<name>), checked there by jsbcub.scenario.parse_scenario")]


GAIN_SETS = ("classical", "thesis", "classical_j3cub_geometry")
"""The gain sets a scenario may fly (controllers/<set>.json)."""


class ControllerTable(Strict):
    gains: Literal[GAIN_SETS] = Field(  # type: ignore[valid-type]
        "classical", description="the gain set: classical (controllers/classical.json, "
        "designed on j3cub), thesis (the thesis's own), classical_j3cub_geometry (the same "
        "design rules on the geometry twin: the autopilot adapted to it)")
    loops: Annotated[list[LoopName], Field(max_length=32)] = []


class _Command(Strict):
    signal: SIGNAL
    value: float

    @model_validator(mode="after")
    def _value_range(self) -> _Command:
        lim = _SIGNAL_RANGE[self.signal]
        if abs(self.value) > lim:
            raise ValueError(f"value = {self.value!r} is out of range for signal "
                             f"{self.signal!r}; valid: |value| <= {lim:g} (SI, rad)")
        return self


class ConstantCommand(_Command):
    type: Literal["constant"]


class StepCommand(_Command):
    type: Literal["step"]
    at_s: TIME


class RampCommand(_Command):
    type: Literal["ramp"]
    start_s: TIME
    end_s: TIME

    @model_validator(mode="after")
    def _order(self) -> RampCommand:
        if not self.end_s > self.start_s:
            raise ValueError(f"ramp end_s = {self.end_s!r} must be after start_s = "
                             f"{self.start_s!r}; valid: end_s > start_s")
        return self


class DoubletCommand(_Command):
    type: Literal["doublet"]
    start_s: TIME
    half_period_s: _num(0.0, LIMITS["duration_s"], lo_open=True, unit="s")


class WaypointsCommand(Strict):
    type: Literal["waypoints"]
    signal: SIGNAL
    times_s: Annotated[list[TIME], Field(min_length=1, max_length=LIMITS["list_len"])]
    values: Annotated[list[float], Field(min_length=1, max_length=LIMITS["list_len"])]

    @model_validator(mode="after")
    def _shape(self) -> WaypointsCommand:
        if len(self.times_s) != len(self.values):
            raise ValueError(f"times_s has {len(self.times_s)} entries, values "
                             f"{len(self.values)}; valid: one value per time")
        if any(b < a for a, b in zip(self.times_s, self.times_s[1:], strict=False)):
            raise ValueError("times_s must not decrease; valid: non-decreasing times")
        lim = _SIGNAL_RANGE[self.signal]
        if any(abs(v) > lim for v in self.values):
            raise ValueError(f"values out of range for signal {self.signal!r}; valid: "
                             f"|value| <= {lim:g} (SI, rad)")
        return self


Command = Annotated[ConstantCommand | StepCommand | RampCommand | DoubletCommand
                    | WaypointsCommand, Field(discriminator="type")]


def _log_signals() -> tuple[str, ...]:
    from .state import AIR_NAMES, INPUT_NAMES, STATE_NAMES, WIND_NAMES
    return (*STATE_NAMES, *AIR_NAMES, *WIND_NAMES, *(f"cmd_{n}" for n in INPUT_NAMES),
            *(f"pos_{n}" for n in INPUT_NAMES))


class OutputsTable(Strict):
    track: Annotated[list[SIGNAL], Field(max_length=7)] = []
    decay: Annotated[list[Annotated[str, Field(max_length=40)]], Field(max_length=20)] = []
    plots: Annotated[list[Annotated[str, Field(max_length=40)]], Field(max_length=20)] = []
    model_following: bool = False
    airspeed_step_cost: bool = False

    @model_validator(mode="after")
    def _decay_signals(self) -> OutputsTable:
        names = _log_signals()
        for i, s in enumerate(self.decay):
            if s not in names:
                raise ValueError(f"decay[{i}]: unknown signal {s!r}; valid: "
                                 f"{', '.join(names)}")
        return self


# environment (jsbcub.environment.Environment.from_dict)
class WindTable(Strict):
    speed_mps: SPEED
    from_rad: ANGLE = 0.0
    down_mps: _num(-10.0, 10.0, unit="m/s") = 0.0


class GustTable(Strict):
    start_s: TIME
    amplitude_mps: _num(-LIMITS["wind_mps"], LIMITS["wind_mps"], unit="m/s")
    axis: Literal["u", "v", "w", "north", "east", "down"] = "w"
    length_m: _num(0.0, 1e5, lo_open=True, unit="m") | None = None
    duration_s: _num(0.0, LIMITS["duration_s"], lo_open=True, unit="s") | None = None

    @model_validator(mode="after")
    def _one_extent(self) -> GustTable:
        if (self.length_m is None) == (self.duration_s is None):
            raise ValueError("a gust needs exactly one of length_m or duration_s; valid: "
                             "length_m = <m flown> or duration_s = <s>")
        return self


_SIGMA = _num(0.0, 20.0, unit="m/s")
_SCALE = _num(0.0, 1e5, lo_open=True, unit="m")


class ContinuousTurbulenceTable(Strict):
    model: Literal["dryden", "von_karman"]
    seed: SEED = 0
    span_m: _num(0.0, 20.0, lo_open=True, unit="m") = 2.68
    angular: bool = True
    w20_mps: SPEED | None = None
    altitude_m: _num(0.0, LIMITS["altitude_m"][1], lo_open=True, unit="m") | None = None
    sigma_u_mps: _SIGMA | None = None
    sigma_v_mps: _SIGMA | None = None
    sigma_w_mps: _SIGMA | None = None
    L_u_m: _SCALE | None = None
    L_v_m: _SCALE | None = None
    L_w_m: _SCALE | None = None


class JSBSimTurbulenceTable(Strict):
    model: Literal["jsbsim_milspec", "jsbsim_tustin"]
    w20_mps: SPEED
    severity: _int(1, 7) = 3
    seed: _int(1, LIMITS["seed"]) = 1


class NoTurbulenceTable(Strict):
    model: Literal["none"]


Turbulence = Annotated[ContinuousTurbulenceTable | JSBSimTurbulenceTable | NoTurbulenceTable,
                       Field(discriminator="model")]


class ShearTable(Strict):
    w20_mps: SPEED
    from_rad: ANGLE = 0.0
    z0_m: _num(0.0, 6.096, lo_open=True, hi_open=True, unit="m") = 0.15 * 0.3048


class EnvironmentTable(Strict):
    """[environment] of a scenario: jsbcub.environment.Environment.from_dict's dict."""

    wind: WindTable | None = None
    gusts: Annotated[list[GustTable], Field(max_length=100)] | None = []
    turbulence: Turbulence | None = None
    shear: ShearTable | None = None


class ParametersTable(Strict):
    """[parameters] of a scenario: the aircraft's parameters pinned for this flight
    (jsbcub.uncertainty.apply_parameters; a Monte Carlo sample written back as a scenario).
    Absent keys keep the aircraft's values. Coefficient names and their ranges (the
    aircraft's coefficients.toml [min, max]) are checked against the aircraft flown."""

    mass_scale: _num(0.5, 2.0) | None = None
    cg_shift_m: _num(-0.2, 0.2, unit="m") | None = None
    servo_bandwidth_rad_s: _num(0.1, 1000.0, unit="rad/s") | None = None
    coefficients: Annotated[dict[Annotated[str, Field(max_length=40)], float],
                            Field(max_length=200)] = {}


class RequirementEntry(Strict):
    """One [[requirement]] of a scenario: a metric of its result (a dotted path such as
    ``theta.settling_time_s`` in ``metrics``, or a top-level key such as
    ``max_abs_beta_deg``) at most `max` and/or at least `min`; a missing (None) metric
    fails. Judged by jsbcub.montecarlo."""

    name: Slug
    metric: Annotated[str, Field(pattern=r"^[A-Za-z_][A-Za-z0-9_.]{0,99}$",
                                 description="a dotted metric path")]
    max: float | None = None
    min: float | None = None

    @model_validator(mode="after")
    def _bound(self) -> RequirementEntry:
        if self.max is None and self.min is None:
            raise ValueError(f"requirement {self.name}: give max, min or both")
        return self


class ScenarioFile(Strict):
    """A scenario TOML file (jsbcub.scenario)."""

    name: Slug
    description: _text() = ""
    duration_s: _num(0.0, LIMITS["duration_s"], lo_open=True, unit="s")
    seed: SEED = 1
    aircraft: Slug = "j3cub"           # the aircraft flown: a folder under aircraft/
    trim: TrimTable = TrimTable()
    initial: InitialTable = InitialTable()
    controller: ControllerTable = ControllerTable()
    environment: EnvironmentTable = EnvironmentTable()
    command: Annotated[list[Command], Field(max_length=100)] = []
    outputs: OutputsTable = OutputsTable()
    parameters: ParametersTable | None = None
    requirement: Annotated[list[RequirementEntry], Field(max_length=100)] = []


# -- gain files --------------------------------------------------------------------------------
GAIN_KEYS: Mapping[str, tuple[frozenset[str], frozenset[str]]] = {
    k: (frozenset(r), frozenset(o)) for k, (r, o) in {
        "pitch_rate_damper": (("kq",), ()),
        "pitch_attitude_pi": (("kp", "ki"), ("kd", "b")),
        "pitch_attitude_pid": (("kp", "ki"), ("kd", "b")),
        "pitch_attitude_classic_pid": (("kp", "ki"), ("kd", "b")),
        "flight_path_hold": (("kp", "ki"), ()),
        "airspeed_hold": (("kp", "ki"), ()),
        "altitude_hold": (("kp", "ki", "k_hdot"), ("theta_limit",)),
        "altitude_hold_throttle": (("kp", "ki"), ("kv_theta", "kiv_theta")),
        "yaw_damper": (("k", "cutoff"), ()),
        "yaw_damper_static": (("k",), ("cutoff",)),
        "roll_attitude": (("k_phi", "ki_phi", "k_p"), ()),
        "heading_hold": (("kp", "ki"), ("k_beta", "ki_beta", "bank_limit",
                                        "roll_rate_limit")),
        "roll": (("kp", "ki", "kd"), ("b",)),
        "yaw": (("kp", "ki", "kd"), ("b",)),
    }.items()}
"""Gains each loop of a gain file needs (required, optional); loops not listed here may
hold any finite gains."""


class GainLoopEntry(Strict):
    gains: dict[Annotated[str, Field(max_length=40)], GAIN]
    requirement: _text() | None = None
    method: _text() | None = None
    note: _text() | None = None
    source: _text() | None = None
    cost: float | None = None
    achieved: dict[str, Any] | None = None
    achieved_linear: dict[str, Any] | None = None
    flown_nonlinear: dict[str, Any] | None = None
    root_locus: dict[str, Any] | None = None          # scripts/design_classical.py's record
    root_locus_inner: dict[str, Any] | None = None    # of the loop and of its inner loop


class GainFile(Strict):
    """controllers/classical.json, thesis.json, axis_classic.json."""

    provenance: dict[str, Any] = {}
    trim: dict[str, float] | None = None
    loops: Annotated[dict[Annotated[str, Field(max_length=80)], GainLoopEntry],
                     Field(min_length=1, max_length=100)]

    @model_validator(mode="after")
    def _gain_keys(self) -> GainFile:
        for name, entry in self.loops.items():
            if name not in GAIN_KEYS:
                continue
            req, opt = GAIN_KEYS[name]
            have = set(entry.gains)
            if req - have:
                raise ValueError(f"loops.{name}.gains: missing {', '.join(sorted(req - have))}"
                                 f"; valid: {', '.join(sorted(req))} (required), "
                                 f"{', '.join(sorted(opt)) or 'nothing'} (optional)")
            if have - req - opt:
                raise ValueError(f"loops.{name}.gains: unknown "
                                 f"{', '.join(sorted(have - req - opt))}; valid: "
                                 f"{', '.join(sorted(req | opt))}")
        return self


# -- tuned controller JSON -----------------------------------------------------------------------
class TunedController(Strict):
    label: _text(80)
    kind: Literal["pid", "fuzzy-pid"]
    kp: GAIN
    ki: GAIN
    kd: GAIN
    b: _num(0.0, 10.0) = 1.0
    k1: _num(0.0, LIMITS["gain_abs"], lo_open=True) | None = None
    k2: _num(0.0, LIMITS["gain_abs"], lo_open=True) | None = None
    source: _text() = ""


class TunedFile(Strict):
    """controllers/tuned/<loop>_<kind>.json, written by `jsbcub tune`."""

    controller: TunedController
    loop: Literal["pitch", "roll", "yaw"]
    best_cost: _num(0.0)
    completed: bool
    generation: _int(0, 100_000)
    evaluations: _int(0)
    provenance: dict[str, Any] = {}
    verified_nonlinear: dict[str, Any] | None = None


# -- gain schedule -----------------------------------------------------------------------------
class SchedulePitchGains(Strict):
    kp: GAIN
    ki: GAIN
    kd: GAIN = 0.0
    b: _num(0.0, 10.0) = 1.0


class ScheduleAirspeedGains(Strict):
    kp: GAIN
    ki: GAIN


class SchedulePoint(Strict):
    airspeed_mps: _num(*LIMITS["airspeed_mps"], unit="m/s")
    altitude_m: _num(*LIMITS["altitude_m"], unit="m")
    ok: bool
    reason: _text() | None = None
    gains: SchedulePitchGains | None = None
    airspeed_gains: ScheduleAirspeedGains | None = None
    model_rms_error: float | None = None
    airspeed_model_rms_error: float | None = None
    airspeed_achieved_linear: dict[str, Any] | None = None

    @model_validator(mode="after")
    def _designed(self) -> SchedulePoint:
        if self.ok and (self.gains is None or self.airspeed_gains is None):
            raise ValueError("a point with ok = true needs gains and airspeed_gains; valid: "
                             "both tables of finite gains")
        if not self.ok:
            raise ValueError(f"the grid point {self.airspeed_mps:g} m/s, {self.altitude_m:g} m "
                             f"has no design ({self.reason or 'no reason given'}); valid: "
                             f"every point designed (ok = true), rerun "
                             f"scripts/design_schedule.py")
        return self


class ScheduleFile(Strict):
    """controllers/pitch_schedule.json (scripts/design_schedule.py)."""

    provenance: dict[str, Any] = {}
    points: Annotated[list[SchedulePoint], Field(min_length=4, max_length=10_000)]

    @model_validator(mode="after")
    def _grid(self) -> ScheduleFile:
        v = sorted({p.airspeed_mps for p in self.points})
        h = sorted({p.altitude_m for p in self.points})
        cells = {(p.airspeed_mps, p.altitude_m) for p in self.points}
        if len(v) < 2 or len(h) < 2 or len(cells) != len(v) * len(h) \
                or len(self.points) != len(cells):
            raise ValueError(f"points do not form a full grid (airspeeds {len(v)}, altitudes "
                             f"{len(h)}, points {len(self.points)}); valid: one point per "
                             f"airspeed x altitude, at least 2 x 2")
        return self


# -- ANFIS ---------------------------------------------------------------------------------------
Finite = Annotated[float, Field(description="a finite number")]
Vector = Annotated[list[Finite], Field(max_length=1000)]
Matrix = Annotated[list[Vector], Field(max_length=100_000)]


class AnfisHistory(Strict):
    epochs: _int(0, 1_000_000)
    best_epoch: _int(0, 1_000_000)
    selected_by: Literal["check", "train"]
    n_train: _int(0)
    n_check: _int(0)
    train_rmse: Annotated[list[Finite], Field(max_length=1_000_001)]
    check_rmse: Annotated[list[Finite], Field(max_length=1_000_001)] | None
    step_size: Annotated[list[Finite], Field(max_length=1_000_001)]
    initial_premise: dict[Literal["c", "sigma", "a", "b"], Matrix]


class AnfisModelDoc(Strict):
    """One ANFIS model (jsbcub.anfis.model.ANFIS.to_dict); shapes checked by from_dict."""

    format: Literal["jsbcub.anfis"]
    format_version: Literal[1]
    n_inputs: _int(1, 16)
    n_mfs: _int(1, 64)
    mf: Literal["gauss", "gbell"]
    order: Literal[0, 1]
    input_min: Vector
    input_max: Vector
    premise: dict[Literal["c", "sigma", "a", "b"], Matrix]
    consequent: Matrix
    history: AnfisHistory | None
    provenance: dict[str, Any]


class OuterIntegral(Strict):
    input: Annotated[str, Field(max_length=40)]
    gain: GAIN


class AnfisOutput(Strict):
    channel: Literal["elevator", "aileron", "rudder"]
    inputs: Annotated[list[Annotated[str, Field(max_length=40)]], Field(max_length=16)]
    outer_integral: OuterIntegral | None
    model: AnfisModelDoc


class AnfisFeatureParams(Strict):
    b_theta: _num(0.0, 10.0)
    n_derivative_radps: _num(0.0, 1e4, lo_open=True)
    washout_cutoff_radps: _num(0.0, 1e3, lo_open=True)
    aw_int_e_theta: GAIN
    aw_int_e_phi: GAIN
    aw_int_e_beta: GAIN


class AnfisControllerFile(Strict):
    """controllers/anfis/<name>.json (jsbcub anfis train)."""

    format: Literal["jsbcub.anfis_controller"]
    format_version: Literal[1]
    name: Slug
    description: _text()
    replaces: Annotated[list[Annotated[str, Field(max_length=80)]], Field(max_length=16)]
    feature_params: AnfisFeatureParams
    outputs: Annotated[list[AnfisOutput], Field(min_length=1, max_length=4)]
    provenance: dict[str, Any]


# -- fuzzy PID rule base ---------------------------------------------------------------------
class FuzzySet(Strict):
    shape: Literal["trimf", "zmf", "smf", "trapmf", "gaussmf"]
    params: Annotated[list[Finite], Field(min_length=1, max_length=8)]


class FuzzyVariable(Strict):
    description: _text() = ""
    universe: Annotated[list[Finite], Field(min_length=2, max_length=2)]
    samples: _int(3, 100_000)
    sets: Annotated[dict[Annotated[str, Field(max_length=8)], FuzzySet],
                    Field(min_length=1, max_length=32)]


class FuzzyRules(Strict):
    rows: Literal["de", "e"]
    columns: Literal["de", "e"]
    cell: Annotated[list[Literal["kp", "ki", "kd"]], Field(min_length=3, max_length=3)]
    table: dict[str, dict[str, Annotated[str, Field(max_length=8)]]]


class FuzzyRulesFile(Strict):
    """controllers/fuzzy_pid_rules.json (jsbcub.fuzzy.FuzzyPIDRules); the rule semantics
    (sets covering the universe, complete table) are checked by FuzzyPIDRules."""

    format: Literal["jsbcub.fuzzy-pid-rules/1"]
    name: Annotated[str, Field(max_length=80)]
    description: _text(4000) = ""
    provenance: dict[str, Any] = {}
    inputs: dict[Literal["e", "de"], FuzzyVariable]
    outputs: dict[Literal["kp", "ki", "kd"], FuzzyVariable]
    rules: FuzzyRules


# -- aircraft coefficients.toml -----------------------------------------------------------------
class Geometry(Strict):
    mass_kg: _num(0.1, 100.0, unit="kg")
    ixx_kgm2: _num(0.0, 100.0, lo_open=True, unit="kg m^2")
    iyy_kgm2: _num(0.0, 100.0, lo_open=True, unit="kg m^2")
    izz_kgm2: _num(0.0, 100.0, lo_open=True, unit="kg m^2")
    ixz_kgm2: _num(-100.0, 100.0, unit="kg m^2")
    wing_area_m2: _num(0.0, 20.0, lo_open=True, unit="m^2")
    wing_span_m: _num(0.0, 20.0, lo_open=True, unit="m")
    mean_chord_m: _num(0.0, 5.0, lo_open=True, unit="m")
    fuselage_length_m: _num(0.0, 20.0, lo_open=True, unit="m")
    htail_area_m2: _num(0.0, 10.0, lo_open=True, unit="m^2")
    htail_arm_m: _num(0.0, 10.0, lo_open=True, unit="m")
    vtail_area_m2: _num(0.0, 10.0, lo_open=True, unit="m^2")
    vtail_arm_m: _num(0.0, 10.0, lo_open=True, unit="m")
    cg_x_m: _num(-10.0, 10.0, unit="m")
    cg_z_m: _num(-10.0, 10.0, unit="m")
    engine_x_m: _num(-10.0, 10.0, unit="m")
    thrust_z_m: _num(-10.0, 10.0, unit="m")
    fuel_kg: _num(0.0, 50.0, unit="kg")


class GearContact(Strict):
    """One [[gear.contact]]: a JSBSim BOGEY contact point in the structural frame (x aft,
    y right, z up, m), its spring and damper (per contact) and its brake group."""

    name: Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_]{0,39}$",
                               description="an identifier (letters, digits, '_')")]
    x_m: _num(-10.0, 10.0, unit="m")
    y_m: _num(-10.0, 10.0, unit="m")
    z_m: _num(-10.0, 10.0, unit="m")
    spring_n_per_m: _num(0.0, 1e7, lo_open=True, unit="N/m")
    damping_n_s_per_m: _num(0.0, 1e6, unit="N s/m")
    brake_group: Literal["NONE", "LEFT", "RIGHT", "CENTER"] = "NONE"
    method: _text(4000)


class Gear(Strict):
    """[gear] of an aircraft: friction of every wheel and its contact points (at least
    three, for the aircraft to stand)."""

    static_friction: _num(0.0, 2.0)
    dynamic_friction: _num(0.0, 2.0)
    rolling_friction: _num(0.0, 1.0)
    method: _text(4000)
    contact: Annotated[list[GearContact], Field(min_length=3, max_length=20)]


class CoefficientRow(Strict):
    name: Annotated[str, Field(pattern=r"^[A-Za-z][A-Za-z0-9_]{0,39}$",
                               description="an identifier (letters, digits, '_')")]
    axis: Literal["lift", "drag", "pitch", "side", "roll", "yaw"]
    value: _num(-1000.0, 1000.0)
    estimate: _num(-1000.0, 1000.0)
    min: _num(-1000.0, 1000.0)
    max: _num(-1000.0, 1000.0)
    method: _text(4000)
    unit: _text(20) = "-"

    @model_validator(mode="after")
    def _in_range(self) -> CoefficientRow:
        if not self.min <= self.value <= self.max:
            raise ValueError(f"{self.name}: value {self.value:g} lies outside its physical "
                             f"range; valid: min {self.min:g} <= value <= max {self.max:g}")
        return self


REQUIRED_COEFFICIENTS = (
    "CL0", "CLalpha", "CLmax", "alpha_stall", "CLq", "CLalphadot", "CLde", "CD0", "CD_k",
    "CL_mindrag", "CDde", "CDbeta2", "Cm0", "Cmalpha", "Cmq", "Cmalphadot", "Cmde", "CYbeta",
    "CYp", "CYr", "CYdr", "Clbeta", "Clp", "Clr", "Clda", "Cldr", "Cnbeta", "Cnp", "Cnr",
    "Cnda", "Cndr")
"""The coefficients j3cub.xml is rendered from (jsbcub.airframe)."""


class CoefficientsFile(Strict):
    """aircraft/<name>/coefficients.toml (jsbcub.airframe.load_airframe)."""

    geometry: Geometry
    coefficient: Annotated[list[CoefficientRow], Field(min_length=1, max_length=200)]
    gear: Gear | None = None          # landing gear; none: the aircraft cannot stand

    @model_validator(mode="after")
    def _names(self) -> CoefficientsFile:
        seen: set[str] = set()
        for i, c in enumerate(self.coefficient):
            if c.name in seen:
                raise ValueError(f"coefficient[{i}]: {c.name!r} defined twice; valid: each "
                                 f"name once")
            seen.add(c.name)
        missing = [n for n in REQUIRED_COEFFICIENTS if n not in seen]
        if missing:
            raise ValueError(f"coefficient: missing {', '.join(missing)}; valid: every one of "
                             f"{', '.join(REQUIRED_COEFFICIENTS)}")
        return self


# -- GA checkpoint -----------------------------------------------------------------------------
Encoded = Annotated[float | Literal["inf", "-inf", "nan"],
                    Field(description="a finite number or \"inf\", \"-inf\", \"nan\"")]


class CheckpointHistory(Strict):
    generation: Annotated[list[_int(0, 100_000)], Field(max_length=100_001)]
    evaluations: Annotated[list[_int(0)], Field(max_length=100_001)]
    best_cost: Annotated[list[Encoded], Field(max_length=100_001)]
    mean_cost: Annotated[list[Encoded], Field(max_length=100_001)]
    best_fitness: Annotated[list[Encoded], Field(max_length=100_001)]
    mean_fitness: Annotated[list[Encoded], Field(max_length=100_001)]


class CheckpointBest(Strict):
    x: Annotated[list[Encoded], Field(max_length=64)]
    cost: Encoded


class CheckpointFile(Strict):
    """ga_checkpoint.json (jsbcub.ga.engine); the config is checked by GAConfig.from_dict,
    the sizes against it by the engine."""

    format: Literal["jsbcub.ga.checkpoint"]
    version: Literal[1]
    config: dict[str, Any]
    run: dict[str, Any] | None = None
    generation: _int(0, 100_000)
    n_evaluations: _int(0)
    rng_state: dict[str, Any]
    population: Annotated[list[Annotated[list[Encoded], Field(max_length=64)]],
                          Field(max_length=10_000)]
    costs: Annotated[list[Encoded], Field(max_length=10_000)]
    fitness: Annotated[list[Encoded], Field(max_length=10_000)]
    history: CheckpointHistory
    best: CheckpointBest
    written_utc: _text(64)
    versions: dict[str, Any] = {}

    @model_validator(mode="after")
    def _sizes(self) -> CheckpointFile:
        n = len(self.population)
        genes = {len(row) for row in self.population}
        if len(genes) > 1 or len(self.costs) != n or len(self.fitness) != n:
            raise ValueError(f"population: {n} rows of {sorted(genes)} genes, {len(self.costs)} "
                             f"costs, {len(self.fitness)} fitness values; valid: one cost and "
                             f"one fitness per individual, every row as long")
        h = self.history
        lengths = {len(h.generation), len(h.evaluations), len(h.best_cost), len(h.mean_cost),
                   len(h.best_fitness), len(h.mean_fitness)}
        if lengths != {self.generation + 1}:
            raise ValueError(f"history: lengths {sorted(lengths)} for generation "
                             f"{self.generation}; valid: generation + 1 entries each")
        return self


# -- validation and messages ----------------------------------------------------------------
M = TypeVar("M", bound=BaseModel)


def validate(model: type[M], data: Any, source: str | Path) -> M:
    """`data` validated against `model`; InputError with a one-line message otherwise."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise InputError(format_error(exc, model, str(source))) from None


def read_toml(path: Path | str, what: str = "TOML file") -> dict[str, Any]:
    """The parsed TOML file at `path`; InputError if it is missing, not a file, too large,
    not UTF-8 or not TOML."""
    p = _checked_file(path, what)
    try:
        return tomllib.loads(_read_bytes(p, what).decode("utf-8"))
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start}); valid: a "
                         f"UTF-8 {what}") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p}: not valid TOML: {exc}; valid: {_a(what)}") from None
    except RecursionError:
        raise InputError(f"{p}: nested too deeply; valid: {_a(what)}") from None


def unique_keys(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """json's object_pairs_hook that refuses a duplicate key (json keeps the last one)."""
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise ValueError(f"duplicate key {k!r}")
        out[k] = v
    return out


def read_json(path: Path | str, what: str = "JSON file") -> Any:
    """The parsed JSON file at `path` (duplicate keys refused); InputError if it is
    missing, not a file, too large or not JSON. NaN and Infinity literals are read as
    floats so that the schema refuses them naming their key path."""
    import json
    p = _checked_file(path, what)
    try:
        return json.loads(_read_bytes(p, what).decode("utf-8"), object_pairs_hook=unique_keys)
    except UnicodeDecodeError as exc:
        raise InputError(f"{p}: not UTF-8 text ({exc.reason} at byte {exc.start}); valid: a "
                         f"UTF-8 {what}") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"{p}: not valid JSON: {exc}; valid: {_a(what)}") from None
    except ValueError as exc:
        raise InputError(f"{p}: {exc}; valid: {_a(what)} with unique keys") from None
    except RecursionError:
        raise InputError(f"{p}: nested too deeply; valid: {_a(what)}") from None


def _a(what: str) -> str:
    return ("an " if what[:1].lower() in "aeiou" else "a ") + what


def _read_bytes(p: Path, what: str) -> bytes:
    try:
        return p.read_bytes()
    except OSError as exc:
        raise InputError(f"{p}: cannot read the {what} ({exc.strerror or exc}); valid: a "
                         f"readable file") from None


def _checked_file(path: Path | str, what: str) -> Path:
    p = Path(path)
    try:
        st = p.stat()
    except FileNotFoundError:
        raise InputError(f"{p}: {what} not found; valid: an existing file") from None
    except NotADirectoryError:
        raise InputError(f"{p}: {what} not found (a parent is not a folder); valid: an "
                         f"existing file") from None
    except OSError as exc:
        raise InputError(f"{p}: cannot read the {what} ({exc.strerror}); valid: a readable "
                         f"file") from None
    except ValueError as exc:                    # e.g. an embedded NUL byte
        raise InputError(f"{str(path)!r}: not a usable path ({exc}); valid: a file path "
                         f"without NUL bytes") from None
    import stat as _stat
    if _stat.S_ISDIR(st.st_mode):
        raise InputError(f"{p}: is a folder, not {_a(what)}; valid: a file")
    if not _stat.S_ISREG(st.st_mode):
        raise InputError(f"{p}: is not a regular file; valid: {_a(what)}")
    if st.st_size > LIMITS["file_bytes"]:
        raise InputError(f"{p}: {st.st_size} bytes; valid: {_a(what)} of at most "
                         f"{LIMITS['file_bytes']} bytes")
    return p


def format_error(exc: ValidationError, model: type[BaseModel], source: str) -> str:
    """The first error of `exc` as ``<file>: <key.path>: <what is wrong>; valid: ...``."""
    err = exc.errors(include_url=False)[0]
    loc = tuple(err["loc"])
    kind = err["type"]
    ctx = err.get("ctx") or {}
    field, tags = _type_at(model, loc)
    path = _path(tuple(p for i, p in enumerate(loc) if i not in tags))
    if kind == "extra_forbidden":
        parent, _ = _type_at(model, loc[:-1])
        return f"{source}: {path}: unknown key; valid: {_describe_keys(parent)}"
    if kind in ("union_tag_invalid", "union_tag_not_found"):
        key = str(ctx.get("discriminator", "type")).strip("'")
        tags_ok = ctx.get("expected_tags") or ", ".join(repr(t) for t in _tags(field))
        if kind == "union_tag_not_found":
            return f"{source}: {_path((*loc, key))}: required key missing; valid: one of " \
                   f"{tags_ok}"
        return f"{source}: {_path((*loc, key))}: got {_short(ctx.get('tag'))}: unknown; " \
               f"valid: one of {tags_ok}"
    valid = _describe(field)
    if kind == "missing":
        return f"{source}: {path}: required key missing; valid: {valid}"
    msg = str(err["msg"])
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
        where = f"{source}: " if not loc else f"{source}: {path}: "  # root: msg names the key
        return f"{where}{msg}" if "valid:" in msg else f"{where}{msg}; valid: {valid}"
    got = _short(err.get("input"))
    return f"{source}: {path}: got {got}: {msg[0].lower() + msg[1:]}; valid: {valid}"


_TAG_KEYS = ("type", "model")
"""The discriminator keys of the tagged unions above ([[command]] type, turbulence model)."""


def _flat(tp: Any) -> list[Any]:
    """The leaf types of `tp`: Annotated and unions (Optional too) flattened."""
    tp, _ = _unwrap(tp, None)
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return [leaf for a in typing.get_args(tp) if a is not type(None) for leaf in _flat(a)]
    return [tp]


def _tags(at_: _At) -> list[Any]:
    out: list[Any] = []
    for m in _flat(at_.tp):
        if isinstance(m, type) and issubclass(m, BaseModel):
            for key in _TAG_KEYS:
                f = m.model_fields.get(key)
                if f is not None and typing.get_origin(f.annotation) is Literal:
                    out += list(typing.get_args(f.annotation))
                    break
    return out


def _path(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out or "(top level)"


def _short(v: Any) -> str:
    r = repr(v)
    if isinstance(v, str):
        r = f"the string {r}"
    elif isinstance(v, bool):
        r = f"the boolean {r}"
    elif isinstance(v, dict):
        r = "a table" if not v else f"a table with keys {', '.join(map(str, list(v)[:8]))}"
    elif isinstance(v, list):
        r = f"a list of {len(v)}"
    return r if len(r) <= 80 else r[:77] + "..."


# Walking a model along an error location, to say what would be valid there.
class _At:
    def __init__(self, tp: Any, info: FieldInfo | None = None) -> None:
        self.tp, self.info = tp, info


def _unwrap(tp: Any, info: FieldInfo | None) -> tuple[Any, FieldInfo | None]:
    while typing.get_origin(tp) is Annotated:
        args = typing.get_args(tp)
        tp = args[0]
        for a in args[1:]:
            if isinstance(a, FieldInfo) and a.description and (info is None
                                                                or not info.description):
                info = a
    return tp, info


def _members(tp: Any) -> list[Any]:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        return [a for a in typing.get_args(tp) if a is not type(None)]
    return [tp]


def _type_at(model: Any, loc: tuple[Any, ...]) -> tuple[_At, set[int]]:
    """The type at `loc` inside `model`, and which parts of `loc` were union tags."""
    cur = _At(model)
    tags: set[int] = set()
    for i, part in enumerate(loc):
        tp, info = _unwrap(cur.tp, cur.info)
        nxt = None
        for m in _flat(tp):
            if isinstance(m, type) and issubclass(m, BaseModel):
                if isinstance(part, str) and part in m.model_fields:
                    f = m.model_fields[part]
                    nxt = _At(f.annotation, f if f.description else None)
                    break
                continue
            origin = typing.get_origin(m)
            args = typing.get_args(m)
            if origin in (list, tuple) and isinstance(part, int) and args:
                nxt = _At(args[0])
                break
            if origin is dict and isinstance(part, str) and len(args) == 2:
                nxt = _At(args[1])
                break
        if nxt is None:       # a tagged union: the location names the tag
            for m in _flat(tp):
                if isinstance(m, type) and issubclass(m, BaseModel) and part in _tags(_At(m)):
                    nxt = _At(m)
                    tags.add(i)
                    break
        if nxt is None:
            return _At(None), tags
        cur = nxt
    return cur, tags


def _describe(at_: _At) -> str:
    tp, info = _unwrap(at_.tp, at_.info)
    if info is not None and info.description:
        desc = info.description
        if len(_members(tp)) > 1 and type(None) in typing.get_args(tp):
            desc += " (or omitted)"
        return desc
    return _describe_type(tp)


def _describe_type(tp: Any) -> str:
    tp, info = _unwrap(tp, None)
    if info is not None and info.description:
        return info.description
    members = _members(tp)
    optional = type(None) in typing.get_args(tp)
    if len(members) > 1:
        return " or ".join(_describe_type(m) for m in members)
    if optional or members[0] is not tp:
        return _describe_type(members[0]) + (" (or omitted)" if optional else "")
    origin = typing.get_origin(tp)
    if origin is Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(tp))
    if origin in (list, tuple):
        args = typing.get_args(tp)
        return f"a list of {_describe_type(args[0])}" if args else "a list"
    if origin is dict:
        args = typing.get_args(tp)
        return f"a table of {_describe_type(args[1])}" if len(args) == 2 else "a table"
    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return _describe_keys(_At(tp))
    return {float: "a finite number", int: "an integer", str: "a string",
            bool: "true or false"}.get(tp, getattr(tp, "__name__", str(tp)))


def _describe_keys(at_: _At) -> str:
    for m in _flat(at_.tp):
        if isinstance(m, type) and issubclass(m, BaseModel):
            req = [k for k, f in m.model_fields.items() if f.is_required()]
            opt = [k for k in m.model_fields if k not in req]
            return ("a table with keys " + ", ".join(req + opt)
                    + (f" (required: {', '.join(req)})" if req else ""))
        if typing.get_origin(m) is dict:
            return "a table of named entries"
    return "a known key"


_ = at  # annotated_types: the constraint types pydantic attaches (kept for readers)
