"""The environment of a flight: steady wind + 1-cosine gusts + continuous turbulence + shear.

:class:`Environment` composes the models of this package; every step, BEFORE
`sim.step()`, :meth:`Environment.apply` evaluates them at the simulator's current state and
writes

* the total wind, NED m/s (air velocity over the ground, positive north = air moving
  north): steady + gusts + turbulence + shear, through `Simulator.set_wind_ned`;
* the rotational gust, body axes rad/s (angular velocity of the air, subtracted from the
  body rates by the airframe): turbulence p_g, q_g, r_g + shear-induced rates, through
  `Simulator.set_gust_rates`.

Body-axis components (turbulence u_g, v_g, w_g; body-axis gusts) are turned into NED with
the attitude of `sim.state()` (3-2-1 Euler angles, v_ned = R v_body). Time `t_s` is flight
time from the start (0 at :func:`start_in_wind`); between two calls the continuous models
advance by the distance flown through the air, the trapezoidal mean airspeed times the
time step. The first call after :meth:`Environment.reset` advances nothing.

JSBSim's run_ic (every `set_state`, `start_flight`, trim evaluation) resets JSBSim's wind to
its initial-condition wind, so the wind must be written after the start and at every step:
that is what :func:`start_in_wind` and :meth:`Environment.apply` do.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ._check import check_keys
from ._frames import dcm_body_to_ned
from .gust import CosineGust
from .turbulence import ContinuousTurbulence, JSBSimDryden, turbulence_from_dict
from .wind import SteadyWind, WindShear

if TYPE_CHECKING:
    from ..sim import Simulator
    from ..trim import TrimResult

__all__ = ["Environment", "EnvSample", "start_in_wind"]

# the absent components, shared (read-only: a sample's arrays are not written in place)
_ZERO3 = np.zeros(3)
_ZERO6 = np.zeros(6)
_ZERO3.flags.writeable = _ZERO6.flags.writeable = False

_VEC_FIELDS = ("wind_ned", "gust_pqr", "steady_ned", "gust_ned", "turbulence_ned",
               "turbulence_pqr", "shear_ned", "shear_pqr")


@dataclass(frozen=True)
class EnvSample:
    """What the environment applied at one instant (SI; NED for *_ned, body axes for
    *_pqr). wind_ned = steady + gust + turbulence + shear; gust_pqr = turbulence_pqr +
    shear_pqr. A JSBSim turbulence backend adds to these inside JSBSim (not included)."""

    time_s: float
    wind_ned: np.ndarray
    gust_pqr: np.ndarray
    steady_ned: np.ndarray
    gust_ned: np.ndarray
    turbulence_ned: np.ndarray
    turbulence_pqr: np.ndarray
    shear_ned: np.ndarray
    shear_pqr: np.ndarray

    COLUMNS: ClassVar[tuple[str, ...]] = ("time_s", *(
        f"{name}_{c}" for name in _VEC_FIELDS
        for c in (("n", "e", "d") if name.endswith("_ned") else ("p", "q", "r"))))

    def as_row(self) -> np.ndarray:
        """One logging row in the order of :attr:`COLUMNS` (m/s, rad/s)."""
        return np.concatenate([[self.time_s], *(getattr(self, f) for f in _VEC_FIELDS)])


class Environment:
    """Composition of the environment models for one flight (module docstring).

    Parameters
    ----------
    wind: a :class:`SteadyWind` or None.
    gusts: :class:`CosineGust` objects (any number).
    turbulence: :class:`Dryden`, :class:`VonKarman`, :class:`JSBSimDryden` or None.
    shear: a :class:`WindShear` or None.
    """

    KEYS = ("wind", "gusts", "turbulence", "shear")

    def __init__(self, wind: SteadyWind | None = None, gusts: Iterable[CosineGust] = (),
                 turbulence: ContinuousTurbulence | JSBSimDryden | None = None,
                 shear: WindShear | None = None) -> None:
        if wind is not None and not isinstance(wind, SteadyWind):
            raise TypeError(f"wind must be a SteadyWind or None, got {type(wind).__name__}")
        self.gusts = tuple(gusts)
        for g in self.gusts:
            if not isinstance(g, CosineGust):
                raise TypeError(f"gusts must be CosineGust objects, got {type(g).__name__}")
        if turbulence is not None and not isinstance(turbulence, (ContinuousTurbulence,
                                                                  JSBSimDryden)):
            raise TypeError("turbulence must be Dryden, VonKarman, JSBSimDryden or None, got "
                            f"{type(turbulence).__name__}")
        if shear is not None and not isinstance(shear, WindShear):
            raise TypeError(f"shear must be a WindShear or None, got {type(shear).__name__}")
        self.wind = wind
        self.turbulence = turbulence
        self.shear = shear
        self._t_prev: float | None = None
        self._v_prev = 0.0

    # -- configuration -------------------------------------------------------------------
    def describe(self) -> dict[str, Any]:
        """JSON-ready configuration, seeds included; `Environment.from_dict` inverts it."""
        return {"wind": None if self.wind is None else self.wind.describe(),
                "gusts": [g.describe() for g in self.gusts],
                "turbulence": None if self.turbulence is None else self.turbulence.describe(),
                "shear": None if self.shear is None else self.shear.describe()}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> Environment:
        """An Environment from a plain dict (the form of :meth:`describe`; missing keys mean
        none). Unknown keys, unknown turbulence models, negative intensities or scale
        lengths and non-positive gust lengths raise ValueError naming them. The dict is
        first checked against the declared schema (jsbcub.schema.EnvironmentTable: keys,
        types, finite numbers in physical ranges; jsbcub.errors.InputError)."""
        from ..schema import EnvironmentTable, validate
        validate(EnvironmentTable, dict(d) if isinstance(d, Mapping) else d, "environment")
        check_keys("environment", d, cls.KEYS)
        wind = d.get("wind")
        gusts = d.get("gusts") or ()
        if isinstance(gusts, Mapping) or not isinstance(gusts, Iterable):
            raise ValueError("environment gusts must be a list of gust mappings")
        shear = d.get("shear")
        return cls(wind=None if wind is None else SteadyWind.from_dict(wind),
                   gusts=[CosineGust.from_dict(g) for g in gusts],
                   turbulence=turbulence_from_dict(d.get("turbulence")),
                   shear=None if shear is None else WindShear.from_dict(shear))

    def __repr__(self) -> str:
        return (f"Environment(wind={self.wind!r}, gusts={self.gusts!r}, "
                f"turbulence={self.turbulence!r}, shear={self.shear!r})")

    # -- running -------------------------------------------------------------------------
    def reset(self, sim: Simulator | None = None, altitude_m: float | None = None) -> None:
        """Start of a flight (after trim): restart gusts, turbulence filters and RNGs
        from their seeds, so that the same Environment flown twice gives identical numbers.
        Low-altitude turbulence without a fixed altitude takes `altitude_m` or else the
        simulator's altitude. With a simulator, JSBSim's own turbulence is switched on
        (JSBSimDryden) or off (any other choice)."""
        self._reset_models(sim, altitude_m)
        if sim is not None:
            self._configure_backend(sim)

    def _reset_models(self, sim: Simulator | None, altitude_m: float | None) -> None:
        for g in self.gusts:
            g.reset()
        if isinstance(self.turbulence, ContinuousTurbulence):
            if altitude_m is None and sim is not None:
                altitude_m = sim.air_data()["altitude_m"]
            self.turbulence.reset(altitude_m)
        self._t_prev = None
        self._v_prev = 0.0

    def _configure_backend(self, sim: Simulator) -> None:
        if isinstance(self.turbulence, JSBSimDryden):
            self.turbulence.enable(sim)
        else:
            JSBSimDryden.disable(sim)

    def apply(self, sim: Simulator, t_s: float) -> EnvSample:
        """Evaluate every model at flight time `t_s` and the simulator's current state,
        write the wind and rotational gust into the simulator, return what was applied.
        Call it every step BEFORE `sim.step()`."""
        airspeed, altitude = sim.airspeed_altitude()
        s = self.evaluate(sim.state(), airspeed, altitude, t_s)
        sim.set_wind_ned(s.wind_ned)
        sim.set_gust_rates(s.gust_pqr)
        return s

    def evaluate(self, state: np.ndarray, airspeed_mps: float, altitude_m: float,
                 t_s: float, advance: bool = True) -> EnvSample:
        """The environment at a given state (12-vector of :mod:`jsbcub.state`), airspeed
        (m/s) and altitude above ground (m), without a simulator. With advance=False the
        models are only read (the next call advances from the previous time)."""
        t_s = float(t_s)
        if self._t_prev is not None and t_s < self._t_prev:
            raise ValueError(f"environment time went backwards: t_s = {t_s} after "
                             f"{self._t_prev} (reset() starts a new flight)")
        v = max(float(airspeed_mps), 0.0)
        t0 = t_s if self._t_prev is None else self._t_prev
        dt = t_s - t0
        v_mean = v if self._t_prev is None else 0.5 * (v + self._v_prev)
        r = dcm_body_to_ned(state[6], state[7], state[8])

        steady = self.wind.ned(t_s) if self.wind is not None else _ZERO3

        gust = np.zeros(3) if self.gusts else _ZERO3
        for g in self.gusts:
            if advance:
                g.advance(t0, t_s, v_mean)
            gust += g.ned(t_s, r)

        turb = _ZERO6
        if isinstance(self.turbulence, ContinuousTurbulence):
            turb = (self.turbulence.step(dt, v_mean) if advance and dt > 0.0
                    else self.turbulence.output())
        turb_ned = r @ turb[:3]
        turb_pqr = turb[3:]

        shear = shear_pqr = _ZERO3
        if self.shear is not None:
            shear = self.shear.ned(altitude_m)
            hdot = -(r @ np.asarray(state[3:6], dtype=float))[2]
            shear_pqr = self.shear.angular_rates(altitude_m, hdot, v, r)

        if advance:
            self._t_prev = t_s
            self._v_prev = v
        return EnvSample(time_s=t_s, wind_ned=steady + gust + turb_ned + shear,
                         gust_pqr=turb_pqr + shear_pqr, steady_ned=steady, gust_ned=gust,
                         turbulence_ned=turb_ned, turbulence_pqr=turb_pqr, shear_ned=shear,
                         shear_pqr=shear_pqr)


def start_in_wind(sim: Simulator, trim_result: TrimResult, env: Environment) -> EnvSample:
    """Start a flight from a no-wind trim so that the aircraft keeps its trimmed AIRspeed
    in the environment's wind.

    `trim` leaves ground velocity = air velocity (no wind). This resets `env`, sets the
    state with ground velocity = trimmed air velocity + the environment's wind at t = 0
    (body axes), via `sim.set_state(x, trim_result.inputs)`, `set_trims`,
    `set_inputs([0, 0, 0, 0])` and `start_flight()`, switches on a JSBSim turbulence
    backend and writes the wind (run_ic reset it) with `env.apply(sim, 0.0)`, whose sample
    it returns; continue with `env.apply(sim, k * sim.dt)` before each `sim.step()`.

    `set_state` evaluates the initial condition, and settles the engine, in still air
    (run_ic imposes JSBSim's initial-condition wind, zero): the first step's integrator
    history and the RPM are those of the ground speed. Measured effect with a 5 m/s
    headwind: airspeed within 0.01 m/s of the trim over 20 s. (Calling
    `sim.settle_engine()` afterwards would fix the RPM but, with no run_ic after it, moves
    the aircraft ~1.4 km east: the Earth turns under the frozen state while it settles.)
    """
    x = np.array(trim_result.state, dtype=float)
    altitude = -x[2]
    env._reset_models(sim, altitude)
    sim.set_jsbsim_turbulence("none")     # Tustin turns zero-dt evaluations into NaN
    sim.set_gust_rates((0.0, 0.0, 0.0))   # no rates of a previous flight in the IC
    r = dcm_body_to_ned(x[6], x[7], x[8])
    s0 = env.evaluate(x, trim_result.airspeed_mps, altitude, 0.0, advance=False)
    x[3:6] += r.T @ s0.wind_ned
    if not math.isfinite(float(np.sum(x))):
        raise ValueError("the environment's initial wind is not finite")
    sim.set_state(x, trim_result.inputs)
    sim.set_trims(trim_result.inputs)
    sim.set_inputs((0.0, 0.0, 0.0, 0.0))
    sim.start_flight()
    env._configure_backend(sim)
    return env.apply(sim, 0.0)
