"""Open-loop validation of the linear models against the nonlinear JSBSim model.

Thesis sec. 4.3 (Figs 4.11-4.35) and Appendix B. Conventions:

* Every case starts from the trim at 15 m/s, 150 m (or the given trim) and is flown for the
  same time through JSBSim and through the linear model of :mod:`jsbcub.linearize`.
* The linear model is driven by the surface positions that JSBSim's actuators actually
  produced in the nonlinear flight (so the servo 10/(s+10) and its limits act on both), and
  its states are deviations from trim; the nonlinear traces are reported as deviations too.
* Doublet: +A for `half_period_s`, then -A for `half_period_s`, starting at `start_s`,
  zero otherwise (thesis Fig. 4.11 gives no timing; ours is 0.5 s + 0.5 s from t = 0.5 s).
* NRMSE of a state = RMS(nonlinear - linear) / (max - min of the nonlinear response).
* beta: nonlinear from JSBSim's air data; linear beta = v / V0 (small-angle).
* Impulse responses are free responses from the initial condition x0 = B e (an impulse in
  that input), flown the same way through JSBSim from trim + eps B e and scaled by 1/eps.
Every nonlinear flight here is :func:`jsbcub.flight.fly` (the flight kernel, open loop).
All SI units and radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import control as ct
import numpy as np

from .flight import FlightLog, fly
from .kernel import start_at
from .linearize import LinearModel
from .modes import ModalAnalysis
from .sim import Simulator
from .state import input_index, state_index
from .trim import TrimResult

__all__ = ["doublet", "DoubletCase", "run_doublets", "nrmse", "ResponsePair",
           "modal_responses", "impulse_responses", "lateral_pulses", "SURFACE_STATES",
           "restore_trim"]

SURFACE_STATES = {"elevator": ("u", "w", "q", "theta"),
                  "aileron": ("beta", "p", "r", "phi"),
                  "rudder": ("beta", "p", "r", "phi")}
_SUBSYSTEM = {"elevator": "longitudinal", "aileron": "lateral", "rudder": "lateral"}


def doublet(t: float, amplitude: float, start_s: float = 0.5,
            half_period_s: float = 0.5) -> float:
    """The doublet signal at time t."""
    if start_s <= t < start_s + half_period_s:
        return amplitude
    if start_s + half_period_s <= t < start_s + 2 * half_period_s:
        return -amplitude
    return 0.0


def nrmse(nonlinear: np.ndarray, linear: np.ndarray) -> float:
    """RMS of the difference over the range of the nonlinear response."""
    rng = float(np.max(nonlinear) - np.min(nonlinear))
    if rng <= 0.0:
        return math.nan
    return float(np.sqrt(np.mean((nonlinear - linear) ** 2)) / rng)


def restore_trim(sim: Simulator, tr: TrimResult) -> None:
    """Put `sim` back at the trim point, commands zero and trims in the FCS trim channels."""
    start_at(sim, tr.state, tr.inputs)


def _deviation(log: FlightLog, tr: TrimResult, name: str) -> np.ndarray:
    if name == "beta":
        return log.signal("beta_rad") - tr.beta_rad
    return log.signal(name) - tr.state[state_index(name)]


@dataclass
class ResponsePair:
    """A nonlinear and a linear response of the same excitation, as deviations from trim."""

    name: str
    time_s: np.ndarray
    signals: tuple[str, ...]
    nonlinear: np.ndarray          # (n, len(signals))
    linear: np.ndarray
    meta: dict = field(default_factory=dict)

    def error(self) -> dict[str, float]:
        """NRMSE per signal."""
        return {s: nrmse(self.nonlinear[:, i], self.linear[:, i])
                for i, s in enumerate(self.signals)}


@dataclass
class DoubletCase(ResponsePair):
    surface: str = ""
    amplitude_deg: float = 0.0


def _linear_states(lin: LinearModel, sub: str, t: np.ndarray, u: np.ndarray,
                   x0: np.ndarray | None = None) -> tuple[np.ndarray, list[str]]:
    sys = getattr(lin, sub)
    resp = ct.forced_response(sys, T=t, U=u, X0=0.0 if x0 is None else x0)
    return np.asarray(resp.states).T, list(sys.state_labels)


def _lin_signal(xs: np.ndarray, labels: list[str], name: str, v0: float) -> np.ndarray:
    if name == "beta":
        return xs[:, labels.index("v")] / v0
    return xs[:, labels.index(name)]


def run_doublets(sim: Simulator, tr: TrimResult, lin: LinearModel,
                 amplitudes_deg: Sequence[float] = (1.0, 5.0, 10.0),
                 surfaces: Sequence[str] = ("elevator", "aileron", "rudder"),
                 duration_s: float = 10.0, start_s: float = 0.5,
                 half_period_s: float = 0.5) -> list[DoubletCase]:
    """Doublets on each surface and amplitude through JSBSim and the linear model."""
    cases = []
    for surface in surfaces:
        if surface not in SURFACE_STATES:
            raise ValueError(f"unknown surface {surface!r}; valid: "
                             f"{', '.join(SURFACE_STATES)}")
        k = input_index(surface)
        sub = _SUBSYSTEM[surface]
        sys = getattr(lin, sub)
        j = list(sys.input_labels).index(surface)
        for amp in amplitudes_deg:
            a = math.radians(amp)
            restore_trim(sim, tr)

            def cmd(t: float, x: np.ndarray, a: float = a, k: int = k) -> list[float]:
                u = [0.0, 0.0, 0.0, 0.0]
                u[k] = doublet(t, a, start_s, half_period_s)
                return u
            log = fly(sim, duration_s, cmd)
            t = log.time_s
            u = np.zeros((len(sys.input_labels), len(t)))
            u[j] = log.surfaces[:, k] - tr.inputs[k]
            xs, labels = _linear_states(lin, sub, t, u)
            sig = SURFACE_STATES[surface]
            nl = np.column_stack([_deviation(log, tr, s) for s in sig])
            li = np.column_stack([_lin_signal(xs, labels, s, tr.airspeed_mps) for s in sig])
            cases.append(DoubletCase(name=f"{surface} {amp:g} deg", time_s=t, signals=sig,
                                     nonlinear=nl, linear=li, surface=surface,
                                     amplitude_deg=float(amp)))
    restore_trim(sim, tr)
    return cases


def _free_pair(sim: Simulator, tr: TrimResult, lin: LinearModel, sub: str,
               x0_sub: np.ndarray, duration_s: float, signals: tuple[str, ...], name: str,
               scale: float = 1.0, log_every: int = 1) -> ResponsePair:
    """Free response from trim + x0 (in the subsystem's states) of both models."""
    sys = getattr(lin, sub)
    labels = list(sys.state_labels)
    x = tr.state.copy()
    for lab, v in zip(labels, x0_sub, strict=True):
        if lab == "h":
            x[state_index("z_D")] -= v
        else:
            x[state_index(lab)] += v
    start_at(sim, x, tr.inputs)
    log = fly(sim, duration_s, log_every=log_every)
    t = log.time_s
    resp = ct.initial_response(sys, T=t, X0=x0_sub)
    xs = np.asarray(resp.states).T
    nl, li = [], []
    for s in signals:
        if s == "hdot":
            X = log.states
            u, v, w, ph, th = X[:, 3], X[:, 4], X[:, 5], X[:, 6], X[:, 7]
            nl.append(u * np.sin(th) - v * np.sin(ph) * np.cos(th)
                      - w * np.cos(ph) * np.cos(th))            # exact kinematics, no wind
            A = np.asarray(lin.longitudinal_h.A)
            li.append(xs[:, :4] @ A[4, :4])
        else:
            nl.append(_deviation(log, tr, s))
            li.append(_lin_signal(xs, labels, s, tr.airspeed_mps))
    restore_trim(sim, tr)
    return ResponsePair(name=name, time_s=t, signals=signals,
                        nonlinear=np.column_stack(nl) * scale,
                        linear=np.column_stack(li) * scale)


def modal_responses(sim: Simulator, tr: TrimResult, lin: LinearModel, ma: ModalAnalysis,
                    ) -> list[ResponsePair]:
    """Pure short-period and phugoid motions from the real part of their eigenvectors
    (largest component scaled to 2 deg / 1 deg/s / 1 m/s), linear and nonlinear."""
    out = []
    A = np.asarray(lin.longitudinal.A)
    lam, vec = np.linalg.eig(A)
    for name, dur, amp in (("short_period", 2.0, 0.5), ("phugoid", 40.0, 1.0)):
        ev = ma[name].eigenvalue
        i = int(np.argmin(np.abs(lam - ev)))
        v = vec[:, i] / vec[:, i][np.argmax(np.abs(vec[:, i]))]
        x0 = v.real * amp
        out.append(_free_pair(sim, tr, lin, "longitudinal", x0, dur,
                              ("u", "w", "q", "theta"), f"pure {name} motion"))
    return out


def impulse_responses(sim: Simulator, tr: TrimResult, lin: LinearModel,
                      durations_s: Sequence[float] = (20.0, 600.0)) -> list[ResponsePair]:
    """Impulse responses to (u, hdot) from along wind, normal wind, elevator and throttle
    (thesis Appendix B): x0 = eps * B e with the wind columns B_w = -A[:, u or w]."""
    A = np.asarray(lin.longitudinal.A)
    B = np.asarray(lin.longitudinal.B)
    cols = {"along wind u_w": -A[:, 0], "normal wind w_w": -A[:, 1],
            "elevator": B[:, 0], "throttle": B[:, 1]}
    out = []
    for dur in durations_s:
        every = 1 if dur <= 60 else 24
        for name, col in cols.items():
            # eps keeps the nonlinear flight in its linear range: largest initial change
            # 0.5 m/s, 0.5 m/s, 0.02 rad/s-equivalent
            eps = 0.5 / max(np.max(np.abs(col[:2])), 1e-9)
            eps = min(eps, 0.02 / max(abs(col[2]), 1e-9))
            pair = _free_pair(sim, tr, lin, "longitudinal", eps * col, dur, ("u", "hdot"),
                              f"impulse from {name}, {dur:g} s", scale=1.0 / eps,
                              log_every=every)
            pair.meta = {"input": name, "duration_s": dur, "eps": eps}
            out.append(pair)
    return out


def lateral_pulses(sim: Simulator, tr: TrimResult, lin: LinearModel,
                   amplitude_deg: float = 2.0, pulse_s: float = 1.0,
                   duration_s: float = 30.0) -> list[ResponsePair]:
    """Roll, spiral and Dutch-roll responses to aileron and rudder pulses."""
    out = []
    for surface in ("aileron", "rudder"):
        k = input_index(surface)
        a = math.radians(amplitude_deg)
        restore_trim(sim, tr)

        def cmd(t: float, x: np.ndarray, a: float = a, k: int = k) -> list[float]:
            u = [0.0, 0.0, 0.0, 0.0]
            u[k] = a if 0.5 <= t < 0.5 + pulse_s else 0.0
            return u
        log = fly(sim, duration_s, cmd)
        t = log.time_s
        sys = lin.lateral
        u = np.zeros((2, len(t)))
        u[list(sys.input_labels).index(surface)] = log.surfaces[:, k] - tr.inputs[k]
        xs, labels = _linear_states(lin, "lateral", t, u)
        sig = ("beta", "p", "r", "phi")
        out.append(ResponsePair(
            name=f"{surface} pulse {amplitude_deg:g} deg, {pulse_s:g} s", time_s=t,
            signals=sig, nonlinear=np.column_stack([_deviation(log, tr, s) for s in sig]),
            linear=np.column_stack([_lin_signal(xs, labels, s, tr.airspeed_mps)
                                    for s in sig]), meta={"surface": surface}))
    restore_trim(sim, tr)
    return out
