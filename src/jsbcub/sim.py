"""JSBSim adapter: the only module that speaks JSBSim's property names and imperial units.

Everything public is SI and radians, ordered as in :mod:`jsbcub.state`. The adapter

* loads the aircraft from the repository's `aircraft/` folder, with dt set before loading
  (FCS filters and actuators capture the step at load time);
* reads and writes through cached property nodes, each name validated once against the
  property catalog (a misspelled name would otherwise be created silently);
* exposes the raw `FGFDMExec` as :attr:`Simulator.fdm`;
* evaluates the state derivative at an arbitrary state and input without integrating
  (:meth:`Simulator.derivatives`), with the engine brought to its steady RPM for that
  state (quasi-steady engine, see :meth:`Simulator.settle_engine`).

Default step: 1/240 s. The fastest mode of the model (roll, ~ -19 1/s; short period
|lambda| ~ 18 rad/s) gives |lambda| dt < 0.08 there, and the field notes measured 1/120 s
to be too coarse for doublets. JSBSim's own integrators for the rotational rates and the
attitude are rectangular Euler, which flies the fast modes with an error ~ |lambda| dt / 2
(roll tau -3.9 %, short period wn +1.9 % at 1/240 s); jsbcub's default
(:data:`DEFAULT_INTEGRATORS`) is Adams-Bashforth 2 for both, JSBSim's AB2 / AB3 for the
translational rate / position. Together with the alpha rate extrapolated to the current
state (the aircraft's `aero/alphadot-eff-rad_sec`), the free flight then matches the linear
eigenvalues (`jsbcub validate modes-flown` measures it). `Simulator(integrators=...)` or
:meth:`Simulator.set_integrators` choose others; :data:`JSBSIM_INTEGRATORS` are JSBSim's.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from math import isfinite
from pathlib import Path
from typing import Any

import numpy as np

from .errors import DivergenceError, InputError, one_line
from .resources import aircraft_dir
from .state import INPUT_NAMES, STATE_NAMES

__all__ = ["Simulator", "SimulationDiverged", "UnknownPropertyError", "FT", "LBF",
           "DEFAULT_DT", "INTEGRATOR_KEYS", "INTEGRATOR_TYPES", "integrator_type",
           "DEFAULT_INTEGRATORS", "JSBSIM_INTEGRATORS", "NO_GROUND_M"]

FT = 0.3048                  # m per ft
LBF = 4.4482216152605        # N per lbf
SLUG = 14.593902937206       # kg per slug
HP = 745.69987158227         # W per hp
DEFAULT_DT = 1.0 / 240.0
# Terrain elevation when no ground is asked for: below every altitude the model flies
# (jsbcub.schema.LIMITS, from -100 m), so the landing gear never touches in flight.
NO_GROUND_M = -1000.0

# WGS-84, for the local NED position relative to the start point.
_A = 6378137.0
_E2 = 6.69437999014e-3

_INTEGRATORS = ("simulation/integrator/rate/rotational",
                "simulation/integrator/rate/translational",
                "simulation/integrator/position/rotational",
                "simulation/integrator/position/translational")
# Keys of `Simulator(integrators=...)` / `set_integrators`, in the order of _INTEGRATORS.
INTEGRATOR_KEYS = ("rate_rotational", "rate_translational", "position_rotational",
                   "position_translational")
# JSBSim FGPropagate::eIntegrateType. Buss1/2 and local linearization are attitude
# (quaternion) schemes: JSBSim applies them to position_rotational only.
INTEGRATOR_TYPES = {"none": 0, "euler": 1, "trapezoidal": 2, "ab2": 3, "ab3": 4, "ab4": 5,
                    "buss1": 6, "buss2": 7, "local_linearization": 8, "ab5": 9}
_ATTITUDE_ONLY = {6, 7, 8}
# JSBSim's own choice (FGPropagate): Euler, AB2, Euler, AB3.
JSBSIM_INTEGRATORS = {"rate_rotational": "euler", "rate_translational": "ab2",
                      "position_rotational": "euler", "position_translational": "ab3"}
# jsbcub's default: AB2 for the rotational rates and the attitude too (see the module text).
DEFAULT_INTEGRATORS = {"rate_rotational": "ab2", "rate_translational": "ab2",
                       "position_rotational": "ab2", "position_translational": "ab3"}

# Input channels: command properties written by the adapter (SI already: rad, 0..1).
_CMD = ("fcs/throttle-cmd-norm", "fcs/elevator-cmd-rad", "fcs/aileron-cmd-rad",
        "fcs/rudder-cmd-rad")
_TRIM = ("fcs/throttle-trim-norm", "fcs/elevator-trim-rad", "fcs/aileron-trim-rad",
         "fcs/rudder-trim-rad")
_POS = ("fcs/throttle-pos-norm", "fcs/elevator-pos-rad", "fcs/aileron-pos-rad",
        "fcs/rudder-pos-rad")


RESET_IC_FILE = "reset_ic.xml"       # in the aircraft folder's root (Simulator.reset)
# restored by Simulator.reset: every property under these prefixes, and these
_RESET_PREFIXES = ("atmosphere/wind-", "atmosphere/ext/", "atmosphere/turbulence/",
                   "aero/param/")
_RESET_PROPERTIES = frozenset({
    "atmosphere/turb-type", "atmosphere/randomseed", "atmosphere/psiw-rad",
    "position/terrain-elevation-asl-ft", "fcs/throttle-cmd-norm", "fcs/elevator-cmd-rad",
    "fcs/aileron-cmd-rad", "fcs/rudder-cmd-rad", "fcs/throttle-trim-norm",
    "fcs/elevator-trim-rad", "fcs/aileron-trim-rad", "fcs/rudder-trim-rad",
    "fcs/servo-bandwidth-rad_sec", "propulsion/tank/contents-lbs", "metrics/aero-rp-x-in",
    "aero/alphadot-prev-rad_sec", "fcs/alphadot-prev", "ap/enabled"})


class UnknownPropertyError(KeyError):
    """A JSBSim property name that the loaded model does not define."""


class SimulationDiverged(DivergenceError):  # noqa: N818 (reads as an event, like TrimError)
    """The state became non-finite; carries the time and the offending states (a
    jsbcub.errors.DivergenceError: exit code 3 from the command line)."""

    def __init__(self, time_s: float, bad_states: Sequence[str]) -> None:
        super().__init__(f"simulation diverged at t = {time_s:.4f} s: non-finite "
                         f"{', '.join(bad_states)}", time_s, tuple(bad_states))
        self.bad_states = tuple(bad_states)


class Simulator:
    """One JSBSim instance flying the J3-Cub.

    Parameters
    ----------
    aircraft: model name under `aircraft/` (default ``"j3cub"``).
    dt: integration step in s, set before the model is loaded.
    aircraft_root: folder holding the aircraft folders (default: the repository's).
    latitude_deg, longitude_deg: start point (default: Istanbul, where the thesis was made).
    integrators: JSBSim integrator types by key of INTEGRATOR_KEYS, each a name of
        INTEGRATOR_TYPES or its number; keys not given take DEFAULT_INTEGRATORS' type (pass
        JSBSIM_INTEGRATORS for JSBSim's own); see set_integrators.
    ground_m: elevation of the ground (JSBSim's terrain) above sea level, m, for flights
        that touch it (the landing gear of coefficients.toml); None: no ground within reach
        (:data:`NO_GROUND_M`), the default of every flight in the air.
    """

    def __init__(self, aircraft: str = "j3cub", dt: float = DEFAULT_DT,
                 aircraft_root: Path | str | None = None, latitude_deg: float = 41.1,
                 longitude_deg: float = 29.0,
                 integrators: Mapping[str, str | int] | None = None,
                 ground_m: float | None = None) -> None:
        import jsbsim  # imported here so that importing jsbcub stays cheap

        if not (0.0 < dt <= 0.02):
            raise ValueError(f"dt = {dt!r} s is outside (0, 0.02]; the default is 1/240 s")
        root = Path(aircraft_root) if aircraft_root is not None else aircraft_dir()
        model_dir = root / aircraft
        xml = model_dir / f"{aircraft}.xml"
        if not xml.is_file():
            raise FileNotFoundError(f"aircraft file not found: {xml} (aircraft {aircraft!r} "
                                    f"under {root}; available: {_available(root)})")
        self.dt = float(dt)
        self.aircraft = aircraft
        self.model_dir = model_dir
        with _QuietStdout():
            fdm = jsbsim.FGFDMExec(str(root.parent), None)
            fdm.set_debug_level(0)
            fdm.set_aircraft_path(str(root))
            fdm.set_engine_path(str(model_dir / "Engines"))
            fdm.set_systems_path(str(model_dir / "Systems"))
            fdm.set_dt(self.dt)
            try:
                ok = fdm.load_model(aircraft)
            except RuntimeError as exc:      # jsbsim.BaseError: XML parse and model errors
                raise InputError(f"{xml}: JSBSim cannot load it ({one_line(exc)}); valid: a JSBSim "
                                 f"aircraft file (jsbcub build-aircraft renders one)") from None
        if not ok:
            raise InputError(f"{xml}: JSBSim could not load this aircraft; valid: a JSBSim "
                             f"aircraft file (jsbcub build-aircraft renders one)")
        self.fdm = fdm
        self._pm = fdm.get_property_manager()
        self._run = fdm.run
        self._catalog = _catalog(fdm, model_dir)
        self._nodes: dict[str, Any] = {}
        self._lat0 = math.radians(latitude_deg)
        self._lon0 = math.radians(longitude_deg)
        rn = _A / math.sqrt(1.0 - _E2 * math.sin(self._lat0) ** 2)
        self._m_per_rad_lat = rn * (1.0 - _E2) / (1.0 - _E2 * math.sin(self._lat0) ** 2)
        self._m_per_rad_lon = rn * math.cos(self._lat0)

        n = self.node
        self._state_nodes = [n("position/lat-geod-rad"), n("position/long-gc-rad"),
                             n("position/h-sl-ft"), n("velocities/u-fps"),
                             n("velocities/v-fps"), n("velocities/w-fps"),
                             n("attitude/phi-rad"), n("attitude/theta-rad"),
                             n("attitude/psi-rad"), n("velocities/p-rad_sec"),
                             n("velocities/q-rad_sec"), n("velocities/r-rad_sec")]
        self._deriv_nodes = [n("velocities/v-north-fps"), n("velocities/v-east-fps"),
                             n("velocities/v-down-fps"), n("accelerations/udot-ft_sec2"),
                             n("accelerations/vdot-ft_sec2"), n("accelerations/wdot-ft_sec2"),
                             n("velocities/phidot-rad_sec"), n("velocities/thetadot-rad_sec"),
                             n("velocities/psidot-rad_sec"), n("accelerations/pdot-rad_sec2"),
                             n("accelerations/qdot-rad_sec2"), n("accelerations/rdot-rad_sec2")]
        self._cmd_nodes = [n(p) for p in _CMD]
        self._cmd_setters = [nd.set_double_value for nd in self._cmd_nodes]
        self._state_list = _state_reader([nd.get_double_value for nd in self._state_nodes],
                                         self._lat0, self._lon0, self._m_per_rad_lat,
                                         self._m_per_rad_lon)
        self._last: list[float] | None = None     # the state list of the last read
        self._cmd_getters = [nd.get_double_value for nd in self._cmd_nodes]
        self._air_getters = [n(p).get_double_value for p in (
            "velocities/vt-fps", "aero/alpha-rad", "aero/beta-rad", "position/h-sl-ft",
            "aero/qbar-psf", "atmosphere/rho-slugs_ft3")]
        self._trim_nodes = [n(p) for p in _TRIM]
        self._pos_nodes = [n(p) for p in _POS]
        self._pos_getters = [nd.get_double_value for nd in self._pos_nodes]
        self._rpm_node = n("propulsion/engine/propeller-rpm")
        self._wind_setters = [n(f"atmosphere/wind-{c}-fps").set_double_value
                              for c in ("north", "east", "down")]
        self._total_wind_getters = [n(f"atmosphere/total-wind-{c}-fps").get_double_value
                                    for c in ("north", "east", "down")]
        self._gust_rate_setters = [n(f"atmosphere/ext/{c}-gust-rad_sec").set_double_value
                                   for c in "pqr"]
        self._gust_rate_getters = [(n(f"atmosphere/ext/{c}-gust-rad_sec").get_double_value,
                                    n(f"atmosphere/{c}-turb-rad_sec").get_double_value)
                                   for c in "pqr"]
        self._time_node = n("simulation/sim-time-sec")
        self._ic = {k: n("ic/" + k) for k in (
            "lat-geod-rad", "long-gc-rad", "h-sl-ft", "u-fps", "v-fps", "w-fps", "phi-rad",
            "theta-rad", "psi-true-rad", "p-rad_sec", "q-rad_sec", "r-rad_sec")}
        self._integrator_nodes = [n(p) for p in _INTEGRATORS]
        self.set_integrators({**DEFAULT_INTEGRATORS, **(integrators or {})})

        # Thesis sec. 2.2.1: fixed mass and CG, so fuel burn is frozen.
        self["propulsion/fuel_freeze"] = 1.0
        for name, val in (("fcs/mixture-cmd-norm", 1.0), ("propulsion/magneto_cmd", 3.0),
                          ("propulsion/starter_cmd", 0.0)):
            if self.has_property(name):      # piston engines only
                self[name] = val
        if ground_m is not None and not (isfinite(ground_m) and -500.0 <= ground_m <= 9000.0):
            raise ValueError(f"ground_m = {ground_m!r}; valid: a ground elevation of -500..9000 m")
        self.ground_m = NO_GROUND_M if ground_m is None else float(ground_m)
        self["ic/terrain-elevation-ft"] = self.ground_m / FT
        self._ic["lat-geod-rad"].set_double_value(self._lat0)
        self._ic["long-gc-rad"].set_double_value(self._lon0)
        self._ic["h-sl-ft"].set_double_value(150.0 / FT)
        self._ic["u-fps"].set_double_value(15.0 / FT)
        fdm.run_ic()
        self["propulsion/set-running"] = -1.0
        self._reset_ic = str(aircraft_dir() / RESET_IC_FILE)
        # what a flight or a Monte Carlo sample may change, as loaded (reset() restores it),
        # as (setter, value) with the setters bound once: a name lookup in the property
        # tree costs more than the write
        nodes = [self._pm.get_node(name) for name in sorted(self._catalog)
                 if name.startswith(_RESET_PREFIXES) or name in _RESET_PROPERTIES]
        self._restore = [(nd.set_double_value, nd.get_double_value()) for nd in nodes]
        self.reset()

    def reset(self) -> None:
        """Put this instance back where a new one starts, exactly: a reused instance then
        flies bit for bit as a new Simulator with the same arguments would
        (tests/test_sim.py). Restores the properties flights and Monte Carlo samples set
        (winds, gust rates, JSBSim's turbulence, commands and trims, mass, CG, servo
        bandwidth, aerodynamic parameters) to their values as loaded, clears JSBSim's
        initial-condition object (aircraft/reset_ic.xml: its history of earlier settings
        would otherwise leave roundoff in the next start), puts the aircraft at the start
        point and restarts the engine; a parameter set applied by
        :func:`jsbcub.uncertainty.apply_parameters` is undone (it may be applied again). The
        integrator choice is kept. Not reset: the piston engine's oil temperature and
        pressure, which act on nothing."""
        fdm = self.fdm
        self.__dict__.pop("_jsbcub_parameters", None)
        for set_value, val in self._restore:
            set_value(val)
        with _QuietStdout():
            if not fdm.load_ic(self._reset_ic, False):
                raise RuntimeError(f"JSBSim could not load {self._reset_ic}")
        self["ic/terrain-elevation-ft"] = self.ground_m / FT
        self._ic["lat-geod-rad"].set_double_value(self._lat0)
        self._ic["long-gc-rad"].set_double_value(self._lon0)
        self._ic["h-sl-ft"].set_double_value(150.0 / FT)
        self._ic["u-fps"].set_double_value(15.0 / FT)
        fdm.set_sim_time(0.0)
        fdm.run_ic()
        self["propulsion/set-running"] = -1.0
        self._last = None

    # -- properties ---------------------------------------------------------------------
    def node(self, name: str) -> Any:
        """Cached property node; raises UnknownPropertyError for names not in the catalog."""
        nd = self._nodes.get(name)
        if nd is None:
            if name not in self._catalog:
                close = sorted(c for c in self._catalog
                               if c.split("/")[0] == name.split("/")[0])[:12]
                raise UnknownPropertyError(
                    f"unknown JSBSim property {name!r} for aircraft {self.aircraft!r}"
                    + (f"; properties under {name.split('/')[0]}/ include: "
                       f"{', '.join(close)}" if close else ""))
            nd = self._pm.get_node(name)
            self._nodes[name] = nd
        return nd

    def __getitem__(self, name: str) -> float:
        return self.node(name).get_double_value()

    def __setitem__(self, name: str, value: float) -> None:
        self.node(name).set_double_value(float(value))

    def has_property(self, name: str) -> bool:
        """True if the loaded model defines the property."""
        return name in self._catalog

    # -- state and inputs ---------------------------------------------------------------
    @property
    def time_s(self) -> float:
        """Simulation time, s."""
        return self._time_node.get_double_value()

    def state(self) -> np.ndarray:
        """The 12-state vector (SI, rad) in the order of :data:`jsbcub.state.STATES`."""
        x = self._last = self._state_list()
        return np.array(x)

    def measurer(self, make: Callable[..., Any]) -> Callable[[], Any]:
        """The closed loop's one read per step, as a closure: ``make(u, v, w, phi, theta,
        psi, p, q, r, h, airspeed, alpha, beta)`` (SI, rad; the fields of
        :class:`jsbcub.autopilot.Measurement`, which the kernel passes) of the state last read
        by :meth:`state` or :meth:`step` (the state the kernel holds, as Python floats) and
        three air-data nodes read now: the numbers of ``Measurement.from_sim(state,
        air_data())`` without the dict and the per-name lookups."""
        vt, alpha, beta = self._air_getters[:3]
        sim = self

        def measure() -> Any:
            x = sim._last
            if x is None:
                x = sim._last = sim._state_list()
            return make(x[3], x[4], x[5], x[6], x[7], x[8], x[9], x[10], x[11], -x[2],
                        vt() * FT, alpha(), beta())
        return measure

    def inputs(self) -> np.ndarray:
        """The pilot commands [throttle, elevator, aileron, rudder] (trim offsets excluded)."""
        return np.array([g() for g in self._cmd_getters])

    def set_inputs(self, u: Sequence[float]) -> None:
        """Write the pilot commands [throttle 0..1, elevator, aileron, rudder rad]."""
        try:
            u0, u1, u2, u3 = u
        except (TypeError, ValueError):
            raise ValueError(f"inputs must be 4 numbers {INPUT_NAMES}, got "
                             f"{len(u) if hasattr(u, '__len__') else u!r}") from None
        s0, s1, s2, s3 = self._cmd_setters
        s0(u0)
        s1(u1)
        s2(u2)
        s3(u3)

    def trims(self) -> np.ndarray:
        """The trim offsets added to the commands in each FCS channel."""
        return np.array([nd.get_double_value() for nd in self._trim_nodes])

    def set_trims(self, u: Sequence[float]) -> None:
        """Write the trim offsets [throttle, elevator, aileron, rudder]."""
        for nd, val in zip(self._trim_nodes, u, strict=True):
            nd.set_double_value(val)

    def surfaces(self) -> np.ndarray:
        """Actuator outputs [throttle 0..1, elevator, aileron, rudder rad]."""
        return np.array([g() for g in self._pos_getters])

    @property
    def rpm(self) -> float:
        """Propeller speed, rev/min."""
        return self._rpm_node.get_double_value()

    def air_data(self) -> dict[str, float]:
        """Airspeed (m/s), alpha, beta (rad), altitude (m), qbar (Pa), density (kg/m^3)."""
        vt, alpha, beta, h, qbar, rho = self._air_getters
        return {
            "airspeed_mps": vt() * FT,
            "alpha_rad": alpha(),
            "beta_rad": beta(),
            "altitude_m": h() * FT,
            "qbar_pa": qbar() * LBF / FT**2,
            "density_kgpm3": rho() * SLUG / FT**3,
        }

    def airspeed_altitude(self) -> tuple[float, float]:
        """(airspeed m/s, altitude m) of :meth:`air_data`, the two the environment needs
        every step (:meth:`jsbcub.environment.Environment.apply`), without the dict."""
        vt, h = self._air_getters[0], self._air_getters[3]
        return vt() * FT, h() * FT

    def log_reader(self) -> Callable[[], list[float]]:
        """One row of a flight log as a closure returning a list: time (s), the four pilot
        commands, the four surfaces, airspeed (m/s), alpha, beta (rad), altitude (m), RPM,
        thrust (N), the total wind NED (m/s) and the rotational gust p, q, r (rad/s) -- the
        numbers of time_s, inputs(), surfaces(), air_data(), rpm, forces()'s thrust,
        wind_ned() and gust_rates(), read through bound node getters."""
        t = self._time_node.get_double_value
        c0, c1, c2, c3 = self._cmd_getters
        p0, p1, p2, p3 = self._pos_getters
        vt, alpha, beta, h = self._air_getters[:4]
        rpm = self._rpm_node.get_double_value
        thrust = self.node("propulsion/engine/thrust-lbs").get_double_value
        wn, we, wd = self._total_wind_getters
        (ep, tp), (eq, tq), (er, tr) = self._gust_rate_getters

        def read() -> list[float]:
            return [t(), c0(), c1(), c2(), c3(), p0(), p1(), p2(), p3(), vt() * FT, alpha(),
                    beta(), h() * FT, rpm(), thrust() * LBF, wn() * FT, we() * FT, wd() * FT,
                    ep() + tp(), eq() + tq(), er() + tr()]
        return read

    def forces(self) -> dict[str, float]:
        """Lift, drag (wind axes, N), thrust (N), RPM, shaft power (W), weight (N)."""
        return {
            # JSBSim reports the wind-axis aerodynamic forces as lift and drag (positive).
            "lift_n": self["forces/fwz-aero-lbs"] * LBF,
            "drag_n": self["forces/fwx-aero-lbs"] * LBF,
            "side_n": self["forces/fwy-aero-lbs"] * LBF,
            "thrust_n": self["propulsion/engine/thrust-lbs"] * LBF,
            "rpm": self.rpm,
            "shaft_power_w": self["propulsion/engine/power-hp"] * HP,
            "weight_n": self["inertia/weight-lbs"] * LBF,
        }

    # -- environment (SI in, SI out; the models live in jsbcub.environment) ----------------
    def set_wind_ned(self, wind_mps: Sequence[float]) -> None:
        """Write the wind (air velocity over the ground) in NED, m/s: positive north means
        air moving north. jsbcub's environment writes the sum of all its components here
        every step; JSBSim's own turbulence (if enabled) adds to it."""
        n, e, d = self._wind_setters
        n(wind_mps[0] / FT)
        e(wind_mps[1] / FT)
        d(wind_mps[2] / FT)

    def wind_ned(self) -> np.ndarray:
        """The total wind JSBSim applies (steady + gusts + turbulence), NED, m/s."""
        return np.array([g() * FT for g in self._total_wind_getters])

    def set_gust_rates(self, pqr_radps: Sequence[float]) -> None:
        """Rotational gust (air angular velocity in body axes, rad/s): subtracted from the
        body rates in the rate-damping terms of the aerodynamics."""
        fp, fq, fr = self._gust_rate_setters
        p, q, r = pqr_radps
        fp(p)
        fq(q)
        fr(r)

    def gust_rates(self) -> np.ndarray:
        """Rotational gust in body axes, rad/s: jsbcub's plus JSBSim's own turbulence."""
        return np.array([ext() + turb() for ext, turb in self._gust_rate_getters])

    def atmosphere(self) -> dict[str, float]:
        """ISA state at the aircraft (JSBSim's standard atmosphere): density kg/m^3,
        temperature K, pressure Pa, speed of sound m/s."""
        return {"density_kgpm3": self["atmosphere/rho-slugs_ft3"] * SLUG / FT**3,
                "temperature_k": self["atmosphere/T-R"] * 5.0 / 9.0,
                "pressure_pa": self["atmosphere/P-psf"] * LBF / FT**2,
                "speed_of_sound_mps": self["atmosphere/a-fps"] * FT}

    def set_jsbsim_turbulence(self, kind: str, wind_20ft_mps: float = 0.0,
                              severity: int = 0, seed: int = 1) -> None:
        """JSBSim's own turbulence: kind "none", "milspec" (Dryden, type 3) or "tustin"
        (Dryden, type 4); low-altitude intensity from the 20 ft wind (m/s) and the
        MIL-F-8785C severity 0-7 (0 disables). Enable it after trimming: the Tustin form
        turns the state to NaN during zero-dt evaluations (field notes).

        JSBSim's turbulence scales with the height above ground: while it is on and no
        ground_m was given, the terrain sits at sea level (so that height is the altitude,
        not the altitude above NO_GROUND_M's terrain), and back at NO_GROUND_M when off."""
        kinds = {"none": 0, "milspec": 3, "tustin": 4}
        if kind not in kinds:
            raise ValueError(f"unknown JSBSim turbulence {kind!r}; valid: "
                             f"{', '.join(kinds)}")
        if wind_20ft_mps < 0 or not 0 <= severity <= 7:
            raise ValueError(f"turbulence needs wind_20ft_mps >= 0 and severity 0..7, got "
                             f"{wind_20ft_mps}, {severity}")
        if self.ground_m == NO_GROUND_M:
            terrain_m = NO_GROUND_M if kinds[kind] == 0 else 0.0
            self["position/terrain-elevation-asl-ft"] = terrain_m / FT
        self["atmosphere/randomseed"] = float(seed)
        self["atmosphere/turb-type"] = float(kinds[kind])
        self["atmosphere/turbulence/milspec/windspeed_at_20ft_AGL-fps"] = wind_20ft_mps / FT
        self["atmosphere/turbulence/milspec/severity"] = float(severity)

    @property
    def integrators(self) -> dict[str, int]:
        """The JSBSim integrator types in use, by key of INTEGRATOR_KEYS."""
        return {k: int(nd.get_double_value())
                for k, nd in zip(INTEGRATOR_KEYS, self._integrator_nodes, strict=True)}

    def set_integrators(self, integrators: Mapping[str, str | int]) -> None:
        """Choose JSBSim integrators, e.g. ``{"rate_rotational": "ab2"}``; keys not given keep
        their type. The choice lasts through trim, settle_engine and linearize."""
        types = {k: integrator_type(k, v) for k, v in integrators.items()}
        for k, nd in zip(INTEGRATOR_KEYS, self._integrator_nodes, strict=True):
            if k in types:
                nd.set_double_value(float(types[k]))

    # -- running ------------------------------------------------------------------------
    def step(self, n: int = 1) -> np.ndarray:
        """Advance n steps of dt; returns the new state. Raises SimulationDiverged at the
        first non-finite state (checked after every step)."""
        if n < 1:
            raise ValueError(f"step(n) needs n >= 1, got {n}")
        run = self._run
        state = self._state_list
        if n == 1:                      # the closed-loop hot path
            run()
            x = self._last = state()
            if isfinite(sum(x)):
                return np.array(x)
        else:
            for _ in range(n):
                run()
                x = self._last = state()
                if not isfinite(sum(x)):
                    break
            else:
                return np.array(x)
        bad = [STATE_NAMES[i] for i, v in enumerate(x) if not isfinite(v)]
        raise SimulationDiverged(self.time_s, bad)

    def advance(self) -> list[float]:
        """One step of dt, the closed loop's hot path (:func:`jsbcub.kernel.run_flight`):
        the new state as a list of 12 Python floats, the numbers :meth:`step` returns
        without building the array. Raises SimulationDiverged if any is non-finite."""
        self._run()
        x = self._last = self._state_list()
        if isfinite(sum(x)):
            return x
        raise SimulationDiverged(self.time_s,
                                 [STATE_NAMES[i] for i, v in enumerate(x) if not isfinite(v)])

    def set_state(self, x: Sequence[float], u: Sequence[float] | None = None,
                  settle_engine: bool = True) -> None:
        """Put the aircraft at state x with surfaces exactly at u (actuators bypassed), the
        engine at its steady RPM for that state (if settle_engine), and all derived values
        (accelerations, air data, forces) evaluated. Trim offsets are zeroed: u is what the
        surfaces are at. Integration state (actuator filters) is re-initialised."""
        x = np.asarray(x, dtype=float)
        if x.shape != (12,) or not np.all(np.isfinite(x)):
            raise ValueError(f"state must be 12 finite numbers {STATE_NAMES}, got {x!r}")
        ic = self._ic
        ic["lat-geod-rad"].set_double_value(self._lat0 + x[0] / self._m_per_rad_lat)
        ic["long-gc-rad"].set_double_value(self._lon0 + x[1] / self._m_per_rad_lon)
        ic["h-sl-ft"].set_double_value(-x[2] / FT)
        ic["u-fps"].set_double_value(x[3] / FT)
        ic["v-fps"].set_double_value(x[4] / FT)
        ic["w-fps"].set_double_value(x[5] / FT)
        ic["phi-rad"].set_double_value(x[6])
        ic["theta-rad"].set_double_value(x[7])
        ic["psi-true-rad"].set_double_value(x[8])
        ic["p-rad_sec"].set_double_value(x[9])
        ic["q-rad_sec"].set_double_value(x[10])
        ic["r-rad_sec"].set_double_value(x[11])
        if u is not None:
            uu = np.asarray(u, dtype=float)
            if uu.shape != (4,) or not np.all(np.isfinite(uu)):
                raise ValueError(f"inputs must be 4 finite numbers {INPUT_NAMES}, got {u!r}")
            self.set_trims((0.0, 0.0, 0.0, 0.0))
            self.set_inputs(uu)
        fdm = self.fdm
        fdm.set_trim_status(True)       # actuators pass their input straight through
        try:
            fdm.run_ic()
            if settle_engine:
                self.settle_engine()
            # alpha-dot used by the aerodynamics is computed from the previous evaluation's
            # accelerations: iterate the (fast-converging) fixed point at this state.
            fdm.run_ic()
            fdm.run_ic()
        finally:
            fdm.set_trim_status(False)

    def derivatives(self) -> np.ndarray:
        """State derivative at the current (set) state, SI, in state order."""
        v = [nd.get_double_value() for nd in self._deriv_nodes]
        d = np.array(v)
        d[0:6] *= FT
        return d

    def evaluate(self, x: Sequence[float], u: Sequence[float],
                 settle_engine: bool = True) -> np.ndarray:
        """xdot = f(x, u) of the nonlinear JSBSim model, with a steady engine."""
        self.set_state(x, u, settle_engine=settle_engine)
        return self.derivatives()

    def settle_engine(self, tol_rpm: float = 1e-7, max_iter: int = 60) -> float:
        """Bring the propeller to its steady RPM with the airframe frozen.

        The propeller RPM cannot be written in JSBSim, only integrated. With the rigid-body
        integrators switched off, each `run()` advances only the engine/propeller by the
        step size; choosing that step as -1/(d rpmdot / d rpm) (a secant estimate) makes the
        explicit Euler step of JSBSim's propeller a Newton step towards rpmdot = 0.
        Returns the final |rpm change| of the last step."""
        fdm = self.fdm
        nodes = self._integrator_nodes
        # Restore the types in use now (not those at construction): a user's choice stays.
        types = [nd.get_double_value() for nd in nodes]
        for nd in nodes:
            nd.set_double_value(0.0)
        dt = 0.02
        last_change = math.inf
        t_saved = self.time_s
        try:
            rpm0 = self.rpm
            fdm.set_dt(dt)
            fdm.run()
            rpm1 = self.rpm
            f0 = (rpm1 - rpm0) / dt
            last_change = abs(rpm1 - rpm0)
            for _ in range(max_iter):
                if last_change < tol_rpm:
                    break
                fdm.run()
                rpm2 = self.rpm
                f1 = (rpm2 - rpm1) / dt
                last_change = abs(rpm2 - rpm1)
                slope = (f1 - f0) / (rpm2 - rpm1) if rpm2 != rpm1 else 0.0
                dt = min(0.5, max(1e-3, -1.0 / slope)) if slope < 0.0 else 0.02
                fdm.set_dt(dt)
                rpm1, f0 = rpm2, f1
        finally:
            fdm.set_dt(self.dt)
            fdm.set_sim_time(t_saved)      # the settling steps are not flight time
            for nd, t in zip(nodes, types, strict=True):
                nd.set_double_value(t)
        return last_change

    def advance_engine(self, dt: float) -> float:
        """One step of `dt` s of the engine and propeller alone, the airframe frozen (the
        rigid-body integrators off, actuators passing their input through, flight time
        unchanged), from the state last put with :meth:`set_state`. JSBSim's propeller
        steps explicit Euler, so the RPM moves by exactly rpmdot(state) * dt: the means to
        read rpmdot at a state and to put the propeller at a chosen RPM (it cannot be
        written; :func:`jsbcub.linearize.linearize` with engine="state"). Returns the RPM."""
        if not (0.0 < dt <= 1.0):
            raise ValueError(f"advance_engine(dt = {dt!r} s): valid: 0 < dt <= 1")
        fdm = self.fdm
        nodes = self._integrator_nodes
        types = [nd.get_double_value() for nd in nodes]
        t_saved = self.time_s
        for nd in nodes:
            nd.set_double_value(0.0)
        fdm.set_trim_status(True)
        try:
            fdm.set_dt(dt)
            fdm.run()
        finally:
            fdm.set_trim_status(False)
            fdm.set_dt(self.dt)
            fdm.set_sim_time(t_saved)
            for nd, t in zip(nodes, types, strict=True):
                nd.set_double_value(t)
        return self.rpm

    def start_flight(self) -> None:
        """Begin time integration from the state last put with :meth:`set_state`, with the
        actuators initialised at their current commands."""
        self.fdm.set_trim_status(True)
        self.fdm.run_ic()
        self.fdm.set_trim_status(False)


def integrator_type(key: str, value: str | int) -> int:
    """The JSBSim type number of integrator `key` (of INTEGRATOR_KEYS) given as a name of
    INTEGRATOR_TYPES or its number; ValueError naming what is valid otherwise."""
    if key not in INTEGRATOR_KEYS:
        raise ValueError(f"unknown integrator {key!r}; valid: {', '.join(INTEGRATOR_KEYS)}")
    names = {v: k for k, v in INTEGRATOR_TYPES.items()}
    if isinstance(value, str) and value.strip().lower() in INTEGRATOR_TYPES:
        t = INTEGRATOR_TYPES[value.strip().lower()]
    elif isinstance(value, int | float) and not isinstance(value, bool) and value in names:
        t = int(value)
    else:
        raise ValueError(f"integrator {key} = {value!r} is unknown; valid: "
                         f"{', '.join(INTEGRATOR_TYPES)} (or 0-9)")
    if t in _ATTITUDE_ONLY and key != "position_rotational":
        raise ValueError(f"integrator {key} = {names[t]!r} applies to position_rotational only; "
                         f"valid here: none, euler, trapezoidal, ab2, ab3, ab4, ab5")
    return t


def _state_reader(g: list[Callable[[], float]], lat0: float, lon0: float, kn: float,
                  ke: float) -> Callable[[], list[float]]:
    """The hot path of every closed-loop step as a closure: bound node getters and
    constants in local scope, plain floats out (SI, psi wrapped into (-pi, pi])."""
    g0, g1, g2, g3, g4, g5, g6, g7, g8, g9, g10, g11 = g
    two_pi, pi = 2.0 * math.pi, math.pi

    def read() -> list[float]:
        psi = g8()
        if psi > pi:            # JSBSim reports psi in [0, 2 pi)
            psi -= two_pi
        return [(g0() - lat0) * kn, (g1() - lon0) * ke, -g2() * FT, g3() * FT, g4() * FT,
                g5() * FT, g6(), g7(), psi, g9(), g10(), g11()]
    return read


_CATALOGS: dict[tuple, frozenset[str]] = {}


def _catalog(fdm: Any, model_dir: Path) -> frozenset[str]:
    """The property names of the loaded model, read once per process for each version of
    the aircraft folder (keyed by every file's path, size and mtime: a re-rendered
    aircraft is read again); every instance after the first skips the 0.5 ms read."""
    try:
        key = _tree_key(str(model_dir))
    except OSError:
        key = None
    cat = _CATALOGS.get(key) if key is not None else None
    if cat is None:
        cat = frozenset(c.split(" ")[0] for c in fdm.get_property_catalog())
        if key is not None:
            _CATALOGS[key] = cat
    return cat


def _tree_key(folder: str) -> tuple:
    """(path, size, mtime) of every file under `folder`, sorted (os.scandir: cheap)."""
    out = []
    stack = [folder]
    while stack:
        with os.scandir(stack.pop()) as it:
            for e in it:
                if e.is_dir():
                    stack.append(e.path)
                elif e.is_file():
                    st = e.stat()
                    out.append((e.path, st.st_size, st.st_mtime_ns))
    return tuple(sorted(out))


def _available(root: Path) -> str:
    if not root.is_dir():
        return "none (folder missing)"
    names = sorted(p.name for p in root.iterdir() if (p / f"{p.name}.xml").is_file())
    return ", ".join(names) or "none"


class _QuietStdout:
    """Silence JSBSim's banner printed by the C++ library on stdout during load."""

    def __enter__(self) -> None:
        import io
        import sys
        sys.stdout.flush()
        self._fd = os.dup(1)
        self._null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(self._null, 1)
        # a Python-level stdout that is not fd 1 (pytest's capsys, a notebook) gets the
        # banner through the bindings' own writes: swallow those too
        self._py = sys.stdout
        sys.stdout = io.StringIO()

    def __exit__(self, *exc: object) -> None:
        import sys
        sys.stdout = self._py
        os.dup2(self._fd, 1)
        os.close(self._fd)
        os.close(self._null)
