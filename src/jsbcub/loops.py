"""Autopilot loops by name: the registry scenarios, the GA's axis tests and the ANFIS
recording build their loops from.

A scenario names its loops (``[controller] loops = ["altitude_hold", "pitch_attitude_pid"]``)
and a gain set (``controllers/<set>.json``, :func:`load_gains`); :func:`build_autopilot`
turns the names into an :class:`~jsbcub.autopilot.Autopilot`. A name is either

* a registered loop: :data:`LOOP_BUILDERS` maps it to ``factory(gains, trim) -> Loop``
  (`gains`: the loaded gain set, loop name -> gain name -> value; `trim`: a
  :class:`~jsbcub.trim.TrimResult`, or anything with its ``theta_rad``, ``airspeed_mps``);
  :func:`register_loop` adds one. Adding a controller is its module (the Loop) plus one
  ``register_loop`` line below; or
* ``<family>:<name>``: a family of loops built from files by name, e.g. ``anfis:pitch``
  (a trained ANFIS controller). :data:`LOOP_FAMILIES` maps the prefix to the module that
  registers the family (:func:`register_family`) when imported; it is imported on first
  use, so that the registry, and the scenario runner above it, import no family.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .autopilot import (
    AirspeedHold,
    AirspeedPitchHold,
    AltitudeHold,
    AltitudeHoldThrottle,
    Autopilot,
    FlightPathHold,
    HeadingHold,
    Loop,
    PitchAttitude,
    PitchRateDamper,
    RollAttitude,
    SideslipHold,
    YawDamper,
)
from .errors import InputError, ScenarioError
from .gain_schedule import GainTable, ScheduledAirspeedHold, ScheduledPitchAttitude
from .resources import _at_import, controllers_dir

__all__ = ["LOOP_BUILDERS", "LOOP_FAMILIES", "LoopFamily", "register_loop",
           "register_family", "loop_family", "build_loop", "build_autopilot",
           "check_loop_files", "check_loop_names", "load_gains", "CONTROLLERS_DIR"]

CONTROLLERS_DIR = _at_import("controllers")     # jsbcub.resources; controllers_dir() at call

Gains = Mapping[str, Mapping[str, float]]
LoopFactory = Callable[[Gains, Any], Loop]

LOOP_BUILDERS: dict[str, LoopFactory] = {}
"""Registered loops: name -> factory(gains, trim) -> Loop, in registration order."""
_NO_OWN_GAINS: set[str] = set()     # loops whose gains are not under their own name

#: ``<prefix>:<name>`` loop families: prefix -> the module that registers it on import.
LOOP_FAMILIES: dict[str, str] = {
    "anfis": "jsbcub.anfis.control",
}


@dataclass(frozen=True)
class LoopFamily:
    """Loops built by name from files: ``build(name, trim) -> Loop``; ``names()`` the names
    it knows (for validating a scenario); ``what`` says what a name is, for messages."""

    prefix: str
    build: Callable[[str, Any], Loop]
    names: Callable[[], Iterable[str]]
    what: str


_FAMILIES: dict[str, LoopFamily] = {}


def register_loop(name: str, factory: LoopFactory | None = None, *,
                  own_gains: bool = True) -> Any:
    """Register ``factory(gains, trim) -> Loop`` as loop `name` (also as a decorator:
    ``@register_loop("name")``). `own_gains`: the loop reads the gain-set entry of its own
    name, so a gain set without it is refused before any work (False: it reads another
    entry, a schedule or nothing)."""
    def add(f: LoopFactory) -> LoopFactory:
        if name in LOOP_BUILDERS or ":" in name:
            raise ValueError(f"loop name {name!r} is taken or has a ':' (family names)")
        LOOP_BUILDERS[name] = f
        if not own_gains:
            _NO_OWN_GAINS.add(name)
        return f
    return add if factory is None else add(factory)


def register_family(prefix: str, build: Callable[[str, Any], Loop],
                    names: Callable[[], Iterable[str]], what: str) -> LoopFamily:
    """Register the ``<prefix>:<name>`` loops (called by the module LOOP_FAMILIES names)."""
    fam = LoopFamily(prefix, build, names, what)
    _FAMILIES[prefix] = fam
    return fam


def loop_family(prefix: str) -> LoopFamily:
    """The registered family `prefix`, importing its module first (KeyError if unknown)."""
    if prefix not in _FAMILIES:
        importlib.import_module(LOOP_FAMILIES[prefix])      # it registers itself
    return _FAMILIES[prefix]


def _family_name(loop: str) -> tuple[str, str] | None:
    """(prefix, name) of a ``<prefix>:<name>`` loop of a known family, else None."""
    prefix, sep, name = loop.partition(":")
    return (prefix, name) if sep and name and prefix in LOOP_FAMILIES else None


def check_loop_names(loops: Sequence[str], source: str) -> None:
    """InputError naming `source`, the loop and the valid names for the first loop name that
    is neither registered nor a known name of its family."""
    for i, name in enumerate(loops):
        if name in LOOP_BUILDERS:
            continue
        fam = _family_name(name)
        if fam and fam[1] in set(loop_family(fam[0]).names()):
            continue
        forms = ", ".join(f"{p}:<name> ({loop_family(p).what})" for p in LOOP_FAMILIES)
        raise InputError(f"{source}: controller: loops[{i}]: unknown loop {name!r}; valid: "
                         f"{', '.join(LOOP_BUILDERS)}, or {forms}")


# -- gain sets -------------------------------------------------------------------------------
def load_gains(name: str) -> dict[str, dict[str, float]]:
    """Gains per loop from controllers/<name>.json ("classical": designed by
    scripts/design_classical.py; "thesis": the thesis's own, docs/thesis.md#classical-loops;
    "classical_<aircraft>": designed by the same script on another aircraft, e.g. the
    geometry twin)."""
    path = controllers_dir() / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"gain file not found: {path} (run scripts/design_classical.py"
                                f" for classical.json)")
    from .schema import GainFile, read_json, validate
    doc = validate(GainFile, read_json(path, "gain file"), path)
    gains = {k: dict(v.gains) for k, v in doc.loops.items()}
    if name != "classical":          # loops the source does not give: ours
        gains = load_gains("classical") | gains
    return gains


def classical_gains_for(aircraft: str) -> str:
    """The classical gain set designed for `aircraft`: ``classical`` for j3cub,
    ``classical_<aircraft>`` when scripts/design_classical.py --aircraft made one (e.g. the
    geometry twin's), else j3cub's ``classical``."""
    if aircraft != "j3cub" and (controllers_dir() / f"classical_{aircraft}.json").is_file():
        return f"classical_{aircraft}"
    return "classical"


# -- the loops of the classical and the scheduled autopilot ----------------------------------
def _pitch(g: Gains, name: str) -> Loop:
    lp = PitchAttitude(g[name]["kp"], g[name]["ki"], g[name].get("kd", 0.0))
    lp.pid.b = g[name].get("b", 1.0)
    return lp


def _schedule_points() -> list[dict]:
    path = controllers_dir() / "pitch_schedule.json"
    if not path.is_file():
        raise FileNotFoundError(f"gain schedule not found: {path} (run "
                                f"scripts/design_schedule.py)")
    from .schema import ScheduleFile, read_json, validate
    validate(ScheduleFile, doc := read_json(path, "gain schedule"), path)
    return doc["points"]


def _scheduled_pitch(g: Gains, tr: Any) -> Loop:
    return ScheduledPitchAttitude(GainTable.from_points(_schedule_points()))


def _frozen_airspeed(g: Gains, tr: Any) -> Loop:
    """The schedule's airspeed PI frozen at its 15 m/s, 150 m value: the fixed-gain
    comparison that isolates the effect of scheduling."""
    k = GainTable.from_points(_schedule_points(), "airspeed_gains")(15.0, 150.0)
    return AirspeedHold(k["kp"], k["ki"], trim_airspeed=tr.airspeed_mps)


def _scheduled_airspeed(g: Gains, tr: Any) -> Loop:
    return ScheduledAirspeedHold(GainTable.from_points(_schedule_points(), "airspeed_gains"),
                                 trim_airspeed=tr.airspeed_mps)


register_loop("pitch_attitude_scheduled", _scheduled_pitch, own_gains=False)
register_loop("airspeed_hold_scheduled", _scheduled_airspeed, own_gains=False)
register_loop("airspeed_hold_schedule_frozen", _frozen_airspeed, own_gains=False)
register_loop("pitch_rate_damper", lambda g, tr: PitchRateDamper(g["pitch_rate_damper"]["kq"]))
register_loop("pitch_attitude_pi", lambda g, tr: _pitch(g, "pitch_attitude_pi"))
register_loop("pitch_attitude_pid", lambda g, tr: _pitch(g, "pitch_attitude_pid"))
register_loop("flight_path_hold", lambda g, tr: FlightPathHold(
    g["flight_path_hold"]["kp"], g["flight_path_hold"]["ki"], theta_trim=tr.theta_rad))
register_loop("airspeed_hold", lambda g, tr: AirspeedHold(
    g["airspeed_hold"]["kp"], g["airspeed_hold"]["ki"], trim_airspeed=tr.airspeed_mps))
register_loop("altitude_hold", lambda g, tr: AltitudeHold(
    g["altitude_hold"]["kp"], g["altitude_hold"]["ki"], g["altitude_hold"]["k_hdot"],
    theta_trim=tr.theta_rad, limit=g["altitude_hold"].get("theta_limit", 0.26)))
register_loop("altitude_hold_throttle", lambda g, tr: AltitudeHoldThrottle(
    g["altitude_hold_throttle"]["kp"], g["altitude_hold_throttle"]["ki"]))
register_loop("airspeed_pitch_hold", lambda g, tr: AirspeedPitchHold(   # altitude_hold_throttle's
    g["altitude_hold_throttle"]["kv_theta"], g["altitude_hold_throttle"]["kiv_theta"],
    theta_trim=tr.theta_rad, trim_airspeed=tr.airspeed_mps), own_gains=False)
register_loop("yaw_damper", lambda g, tr: YawDamper(g["yaw_damper"]["k"],
                                                    g["yaw_damper"]["cutoff"]))
register_loop("yaw_damper_static", lambda g, tr: YawDamper(g["yaw_damper_static"]["k"], 0.0))
register_loop("roll_attitude", lambda g, tr: RollAttitude(
    g["roll_attitude"]["k_phi"], g["roll_attitude"]["ki_phi"], g["roll_attitude"]["k_p"]))
register_loop("heading_hold", lambda g, tr: HeadingHold(
    g["heading_hold"]["kp"], g["heading_hold"]["ki"],
    g["heading_hold"].get("bank_limit", math.radians(30))))
register_loop("sideslip_hold", lambda g, tr: SideslipHold(      # heading_hold's k_beta, ki_beta
    g["heading_hold"]["k_beta"], g["heading_hold"]["ki_beta"]), own_gains=False)


# -- autopilots ------------------------------------------------------------------------------
def build_loop(name: str, gains: Gains, tr: Any) -> Loop:
    """Loop `name` (registered, or ``<family>:<name>``) with the gain set `gains` at trim
    `tr` (KeyError naming a loop or gain that is not there)."""
    fam = _family_name(name)
    if fam:
        return loop_family(fam[0]).build(fam[1], tr)
    return LOOP_BUILDERS[name](gains, tr)


def build_autopilot(loops: list[str], gains: str, tr: Any) -> Autopilot:
    """The autopilot of a scenario, loops in the given (outer to inner) order."""
    g = load_gains(gains)
    missing = [n for n in loops if n not in g and not _family_name(n)
               and n not in _NO_OWN_GAINS]
    if missing:
        raise ScenarioError(f"{controllers_dir() / (gains + '.json')}: loops: no gains for "
                            f"{', '.join(missing)}; valid: loops the gain set {gains!r} has: "
                            f"{', '.join(g)}")
    built = [build_loop(n, g, tr) for n in loops]
    if "heading_hold" in loops:      # heading changes roll in gently (adverse-yaw sideslip)
        lim = g["heading_hold"].get("roll_rate_limit")
        for lp in built:
            if isinstance(lp, RollAttitude) and lim:
                lp.outer.lo, lp.outer.hi = -lim, lim
    return Autopilot(built)


def check_loop_files(loops: list[str], gains: str) -> None:
    """Read and validate every file the `loops` will read (the gain set, the gain schedule,
    trained controllers of a family) by building them at a stand-in trim point: InputError
    before any work, naming the file."""
    if not loops:
        return
    from types import SimpleNamespace

    import numpy as np
    stand_in = SimpleNamespace(theta_rad=0.0, phi_rad=0.0, airspeed_mps=15.0,
                               altitude_m=150.0, state=np.zeros(12), inputs=np.zeros(4))
    try:
        build_autopilot(loops, gains, stand_in)
    except KeyError as e:
        raise ScenarioError(f"{controllers_dir() / (gains + '.json')}: loops: the gain "
                            f"{e.args[0]!r} that loops {', '.join(loops)} need is missing; "
                            f"valid: the gains of jsbcub.schema.GAIN_KEYS") from None
