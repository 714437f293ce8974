"""jsbcub: the Piper J3-Cub 1/4-scale UAV in JSBSim, from trim to autopilots.

Pipeline (thesis chapters in brackets): aircraft data (`airframe`, ch. 2) -> JSBSim adapter
(`sim`, one state definition in `state`, ch. 3) -> trim (`trim`, sec. 3.2) -> linearize
(`linearize`, ch. 3) -> modal analysis (`modes`, ch. 4) -> flight (`flight`) -> plots.
SI units and radians at every public boundary.

The names a notebook needs are importable from here::

    from jsbcub import Simulator, trim, linearize, analyse_modes, fly

    sim = Simulator()
    tr = trim(sim, airspeed=15.0, altitude=150.0)       # m/s, m
    modes = analyse_modes(linearize(sim, tr))
    log = fly(sim, 10.0)                                 # a FlightLog, SI columns
    log.signal("theta_rad"), log.to_timeresponse()       # python-control TimeResponseData

    from jsbcub import load_scenario, run_scenario
    metrics = run_scenario(load_scenario("scripts/scenarios/pitch_step.toml"))

They load on first use (PEP 562), so ``import jsbcub`` (and ``jsbcub --help``) does not
import JSBSim, scipy or matplotlib.
"""

import importlib
import sys
import types

__version__ = "0.1.0"

# public name -> the module (under jsbcub) that defines it
_API: dict[str, str] = {
    # the model
    "Simulator": "sim", "SimulationDiverged": "sim",
    "trim": "trim", "TrimResult": "trim", "TrimError": "trim",
    "linearize": "linearize", "LinearModel": "linearize",
    "analyse_modes": "modes", "ModalAnalysis": "modes", "Mode": "modes",
    # the environment
    "Environment": "environment",
    # controllers, loops and autopilots
    "PID": "controllers", "LTIFilter": "controllers", "lead_lag": "controllers",
    "washout": "controllers", "FuzzyPID": "controllers.fuzzy_pid",
    "FuzzyPIDRules": "fuzzy", "ANFIS": "anfis",
    "Autopilot": "autopilot", "Loop": "autopilot", "Measurement": "autopilot",
    "build_autopilot": "loops", "register_loop": "loops", "load_gains": "loops",
    # flights and scenarios
    "fly": "flight", "FlightLog": "flight",
    "Scenario": "scenario", "load_scenario": "scenario", "parse_scenario": "scenario",
    "run_scenario": "scenario",
    # errors (exit codes 2 and 3 of the command line)
    "InputError": "errors", "ScenarioError": "errors", "DivergenceError": "errors",
}

__all__ = ["__version__", *_API]


def __getattr__(name: str) -> object:
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value          # resolved once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


class _Package(types.ModuleType):
    """Keeps ``jsbcub.trim`` and ``jsbcub.linearize`` the functions: importing the
    submodules of those names would otherwise replace the package attribute with the
    module (they stay importable, ``from jsbcub.trim import TrimResult``)."""

    def __setattr__(self, name: str, value: object) -> None:
        if isinstance(value, types.ModuleType) and _API.get(name) == name:
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package
