"""Time simulation of the 12-state linear model with the same autopilot code as JSBSim.

The linear model dx' = A dx + B du (about a trim point) is discretised exactly (zero-order
hold) at the control step. The surfaces pass through the servo 10/(s + 10) (thesis ch. 5)
and their travel limits; the throttle acts quasi-steadily like in the linearization, or
through a first-order engine lag when `engine_tau_s` is given. Measurements are formed from
the full state trim + dx with the nonlinear output map (airspeed, alpha, beta), so an
:class:`~jsbcub.autopilot.Autopilot` runs unchanged on this model and on JSBSim: both are
plants of the same flight kernel (:func:`jsbcub.kernel.run_flight`), which calls the
autopilot in the same way on either. This is the design model of the classical loops and
the fast first stage of GA tuning.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy.linalg import expm

from .autopilot import Autopilot, Measurement
from .errors import DivergenceError
from .linearize import LinearModel
from .trim import SURFACE_LIMITS, TrimResult

__all__ = ["LinearSimulation", "LinearLog", "LinearSimulationDiverged"]


class LinearSimulationDiverged(DivergenceError, FloatingPointError):  # noqa: N818 (an event)
    """The linear model's state became non-finite (a DivergenceError with the time and the
    states; a FloatingPointError, as it was before the kernel)."""


class LinearLog:
    """Samples of a linear flight: time, full states (trim + deviation), surfaces, refs."""

    def __init__(self, t: np.ndarray, x: np.ndarray, u: np.ndarray, air: np.ndarray,
                 refs: dict[str, np.ndarray]) -> None:
        self.time_s, self.states, self.surfaces, self.air, self.references = t, x, u, air, refs

    def signal(self, name: str) -> np.ndarray:
        from .state import INPUT_NAMES, STATE_NAMES
        if name in STATE_NAMES:
            return self.states[:, STATE_NAMES.index(name)]
        air = ("airspeed_mps", "alpha_rad", "beta_rad", "altitude_m")
        if name in air:
            return self.air[:, air.index(name)]
        if name.startswith("pos_") and name[4:] in INPUT_NAMES:
            return self.surfaces[:, INPUT_NAMES.index(name[4:])]
        if name.startswith("ref_") and name[4:] in self.references:
            return self.references[name[4:]]
        raise KeyError(f"unknown signal {name!r}")


class LinearSimulation:
    """The linear plant + servos, stepped at `dt`: a plant of the flight kernel
    (``state``, ``measure``, ``set_inputs``, ``step``)."""

    def __init__(self, lin: LinearModel, tr: TrimResult, dt: float = 0.01,
                 servo_bandwidth: float = 10.0, engine_tau_s: float | None = None) -> None:
        A = np.asarray(lin.full.A)
        B = np.asarray(lin.full.B)
        n, m = A.shape[0], B.shape[1]
        # augmented state [dx (12), surfaces (3: elevator, aileron, rudder), throttle lag]
        na = n + 3 + (1 if engine_tau_s else 0)
        Aa = np.zeros((na, na))
        Ba = np.zeros((na, m))
        Aa[:n, :n] = A
        for k in range(3):                     # surface k+1 of the inputs
            Aa[:n, n + k] = B[:, k + 1]
            Aa[n + k, n + k] = -servo_bandwidth
            Ba[n + k, k + 1] = servo_bandwidth
        if engine_tau_s:
            Aa[:n, n + 3] = B[:, 0]
            Aa[n + 3, n + 3] = -1.0 / engine_tau_s
            Ba[n + 3, 0] = 1.0 / engine_tau_s
        else:
            Ba[:n, 0] = B[:, 0]
        M = np.zeros((na + m, na + m))
        M[:na, :na] = Aa * dt
        M[:na, na:] = Ba * dt
        E = expm(M)
        self.Ad, self.Bd = E[:na, :na], E[:na, na:]
        self.n, self.na, self.dt = n, na, dt
        self.tr, self.x0, self.u0 = tr, np.asarray(tr.state, float), np.asarray(tr.inputs,
                                                                                  float)
        self.lim = np.array([SURFACE_LIMITS["elevator"], SURFACE_LIMITS["aileron"],
                             SURFACE_LIMITS["rudder"]])
        self.reset()

    def reset(self, dx0: np.ndarray | None = None) -> None:
        """Back to the trim (plus the deviation `dx0`), inputs zero, time zero."""
        self.z = np.zeros(self.na)
        if dx0 is not None:
            self.z[:self.n] = dx0
        self.du = np.zeros(self.Bd.shape[1])
        self.k = 0

    def state(self) -> np.ndarray:
        """The full state, trim + deviation."""
        return self.x0 + self.z[:self.n]

    def measure(self, x: np.ndarray) -> Measurement:
        """What the autopilot sees at full state `x`: the nonlinear output map (airspeed,
        alpha, beta); the air data ``(V, alpha, beta, h)`` stay in :attr:`air`."""
        u, v, w = x[3], x[4], x[5]
        V = math.sqrt(u * u + v * v + w * w)
        self.air = air = (V, math.atan2(w, u), math.asin(v / V), -x[2])
        return Measurement(u=u, v=v, w=w, phi=x[6], theta=x[7], psi=x[8], p=x[9], q=x[10],
                           r=x[11], h=-x[2], airspeed=V, alpha=air[1], beta=air[2])

    def set_inputs(self, cmd: Sequence[float]) -> None:
        """The autopilot's deltas [throttle, elevator, aileron, rudder], saturated at the
        actuator travel (deviation from trim; throttle 0..1 absolute)."""
        du = np.array(cmd, dtype=float)
        u0, lim = self.u0, self.lim
        du[1:] = np.clip(u0[1:] + du[1:], -lim, lim) - u0[1:]
        du[0] = min(max(u0[0] + du[0], 0.0), 1.0) - u0[0]
        self.du = du

    def step(self) -> np.ndarray:
        """Advance one step of dt with the inputs set; the new full state. Raises
        LinearSimulationDiverged at a non-finite state."""
        self.z = self.Ad @ self.z + self.Bd @ self.du
        if not np.all(np.isfinite(self.z)):
            from .state import STATE_NAMES
            t = self.k * self.dt
            bad = tuple(n for n, v in zip(STATE_NAMES, self.z[:self.n], strict=True)
                        if not math.isfinite(v)) or ("servo",)
            raise LinearSimulationDiverged(f"linear simulation diverged at t = {t:.3f} s",
                                           t, bad)
        self.k += 1
        return self.x0 + self.z[:self.n]

    def fly(self, autopilot: Autopilot, references: Callable[[float], Mapping[str, float]],
            duration_s: float, dx0: np.ndarray | None = None) -> LinearLog:
        """Closed-loop flight of the linear model for duration_s (the flight kernel with
        a :class:`_LinearRecorder`)."""
        from .kernel import run_flight
        self.reset(dx0)
        steps = int(round(duration_s / self.dt))
        # rows 0..steps, each before its step: one step more than rows after the first
        return run_flight(self, steps + 1, loops=autopilot, references=references,
                          logger=_LinearRecorder()).log


class _LinearRecorder:
    """The kernel logger of a linear flight: before every step, time, full state,
    surface positions (the throttle as commanded), air data, and the references."""

    phase = "before"
    every = 1

    def start(self, flight: Any) -> Callable[[int, np.ndarray, Any], None]:
        ls: LinearSimulation = flight.plant
        rows = flight.steps
        self.T = T = np.empty(rows)
        self.X = X = np.empty((rows, ls.n))
        self.U = U = np.empty((rows, 4))
        self.AIR = AIR = np.empty((rows, 4))
        self.refs_log = refs_log = {}
        dt, n, u0 = ls.dt, ls.n, ls.u0

        def record(i: int, x: np.ndarray, refs: Mapping[str, float]) -> None:
            T[i], X[i], AIR[i] = i * dt, x, ls.air
            U[i, 1:] = u0[1:] + ls.z[n:n + 3]
            U[i, 0] = u0[0] + ls.du[0]
            for k, v in refs.items():
                refs_log.setdefault(k, []).append(float(v))
        return record

    def finish(self, rows: int) -> LinearLog:
        return LinearLog(self.T[:rows], self.X[:rows], self.U[:rows], self.AIR[:rows],
                         {k: np.asarray(v[:rows]) for k, v in self.refs_log.items()})
