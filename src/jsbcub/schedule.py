"""Gain scheduling over the envelope (thesis ch. 8 names it): pitch PID and airspeed PI.

Requirement: the same handling everywhere. At each grid point (airspeed, altitude) one
loop-gain factor per loop is designed on the linear model of that point so that its step
response follows the reference, the classical design at 15 m/s, 150 m
(controllers/classical.json): the 0.087 rad pitch step of the 2-DOF pitch PID, and the
1 m/s airspeed step of the throttle PI with the altitude hold on (the loop structure of an
envelope crossing); minimum RMS difference (:func:`fit_gain_factor`). Only the loop gain is
scheduled; the controller zeros stay the reference's. At run time the gains are
interpolated bilinearly from the measured airspeed and altitude (clamped to the grid).

What the design found: the pitch loop is robust (factor 0.95-1.3 over 12-25 m/s, 0-1000 m;
fixed gains settle in 0.64-0.94 s with 5-10 % overshoot everywhere), while the
throttle-to-airspeed gain of the plant grows ~2.6x from 15 to 25 m/s: fixed airspeed gains
overshoot 21-25 % at the fast end where the reference overshoots 10 %; the factor falls
from 1.17 (12 m/s) to 0.38 (25 m/s).

Metric of an envelope crossing (scripts/scenarios/schedule_envelope*.toml): the airspeed
step requirement cost (:func:`airspeed_cost`, ITAE with overshoot/settling penalties, each
step scored over 30 s) summed over its steps; also reported, the pitch model-following
error (:func:`model_following_error`). The table is controllers/pitch_schedule.json
(scripts/design_schedule.py) with provenance; the loops that fly it are in
:mod:`jsbcub.gain_schedule` (re-exported here).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from scipy.optimize import minimize

from .autopilot import AirspeedHold, AltitudeHold, Autopilot, PitchAttitude
from .gain_schedule import GainTable, ScheduledAirspeedHold, ScheduledPitchAttitude

__all__ = ["tune_pitch_pid", "design_schedule_point", "GainTable", "ScheduledPitchAttitude",
           "ScheduledAirspeedHold", "tune_airspeed_model_following", "airspeed_cost",
           "airspeed_step_response", "fit_gain_factor", "reference_airspeed_step",
           "PITCH_STEP", "reference_pitch_model", "model_following_error"]

PITCH_STEP = 0.087
AIRSPEED_STEP_S = 20.0
GAIN_NAMES = ("kp", "ki", "kd", "b")


def tune_pitch_pid(lin, tr, x0: Sequence[float] = (-8.0, -20.0, -0.3, 0.5),
                   kd_on: bool = True, max_settle_s: float = 1.0,
                   max_overshoot_pct: float = 5.0) -> tuple[dict[str, float], dict]:
    """Minimum-ITAE 2-DOF PID (or PI) of the pitch loop on the linear model, with penalties
    where the settling time or overshoot requirement is violated. Returns gains, metrics."""
    from .linear_sim import LinearSimulation
    from .metrics import requirement_cost
    ls = LinearSimulation(lin, tr, dt=0.01, engine_tau_s=0.3)
    th0, v0 = tr.theta_rad, tr.airspeed_mps

    def run(z):
        kp, ki, b = z[0], z[1], float(np.clip(z[-1], 0.0, 1.0))
        kd = z[2] if kd_on else 0.0
        ap = Autopilot([PitchAttitude(kp, ki, kd), AirspeedHold(0.05, 0.02, trim_airspeed=v0)])
        ap.loops[0].pid.b = b
        log = ls.fly(ap, lambda t: {"theta": th0 + PITCH_STEP, "airspeed": v0}, 4.0)
        return requirement_cost(log.time_s, log.signal("theta"), th0 + PITCH_STEP, th0,
                                max_overshoot_pct, max_settle_s, 10.0)

    scale = np.array([3.0, 5.0, 0.1, 0.2] if kd_on else [3.0, 5.0, 0.2])
    x0 = np.asarray(x0 if kd_on else [x0[0], x0[1], x0[-1]], float)
    res = minimize(lambda z: run(z * scale)[0], x0 / scale, method="Nelder-Mead",
                   options={"xatol": 1e-3, "fatol": 1e-6, "maxfev": 300})
    z = res.x * scale
    _, m = run(z)
    g = {"kp": float(z[0]), "ki": float(z[1]), "kd": float(z[2]) if kd_on else 0.0,
         "b": float(np.clip(z[-1], 0.0, 1.0))}
    return g, m


def _pitch_autopilot(g: dict[str, float], v0: float) -> Autopilot:
    ap = Autopilot([PitchAttitude(g["kp"], g["ki"], g["kd"]),
                    AirspeedHold(0.05, 0.02, trim_airspeed=v0)])
    ap.loops[0].pid.b = g["b"]
    return ap


def reference_pitch_model(gains: dict[str, float] | None = None):
    """(LinearSimulation, trim, gains) of the reference pitch loop: the classical design on
    the linear model at 15 m/s, 150 m."""
    from .linear_sim import LinearSimulation
    from .linearize import linearize
    from .loops import load_gains
    from .sim import Simulator
    from .trim import trim
    g = gains or load_gains("classical")["pitch_attitude_pid"]
    sim = Simulator()
    tr = trim(sim, 15.0, 150.0)
    return LinearSimulation(linearize(sim, tr), tr, dt=0.01, engine_tau_s=0.3), tr, g


def model_following_error(t: np.ndarray, theta_ref: np.ndarray, theta: np.ndarray,
                          model=None) -> float:
    """RMS difference (rad) between the flown pitch deviation theta - theta(0) and the
    reference model's response to the same command deviation theta_ref - theta_ref(0)."""
    ls, tr, g = model or reference_pitch_model()
    t = np.asarray(t, float) - t[0]
    dref = np.asarray(theta_ref, float) - theta_ref[0]
    log = ls.fly(_pitch_autopilot(g, tr.airspeed_mps),
                 lambda tt: {"theta": tr.theta_rad + float(np.interp(tt, t, dref)),
                             "airspeed": tr.airspeed_mps}, float(t[-1]))
    model_dev = np.interp(t, log.time_s, log.signal("theta") - tr.theta_rad)
    return float(np.sqrt(np.mean(((np.asarray(theta) - theta[0]) - model_dev) ** 2)))


def fit_gain_factor(respond: Callable[[float], tuple[np.ndarray, np.ndarray]],
                    ref_t: np.ndarray, ref_y: np.ndarray, bounds: tuple[float, float] = (0.05, 5.0)
                    ) -> tuple[float, float]:
    """The loop-gain factor k in `bounds` whose normalised response ``respond(k) -> (t, y)``
    best follows the reference response ref_y(ref_t): (k, RMS mismatch)."""
    from scipy.optimize import minimize_scalar

    def cost(k: float) -> float:
        t, y = respond(k)
        return float(np.sqrt(np.mean((np.interp(ref_t, t, y) - ref_y) ** 2)))

    res = minimize_scalar(cost, bounds=bounds, method="bounded", options={"xatol": 1e-4})
    return float(res.x), float(res.fun)


def tune_pitch_model_following(lin, tr, ref_t: np.ndarray, ref_y: np.ndarray,
                               x0: Sequence[float]) -> tuple[dict[str, float], float]:
    """Scale the reference PID (x0 = kp, ki, kd, b) by one factor k so that the linear step
    response at this point follows ref_y(ref_t), the normalised reference-model step
    response; returns the gains and the RMS mismatch. Only the loop gain is scheduled: the
    PID zeros and the setpoint weight stay the reference's, so the integral action keeps
    its share (a free three-gain fit to the step alone weakened the integrator at high
    speed and lost the slow trim changes of an envelope crossing)."""
    from .linear_sim import LinearSimulation
    ls = LinearSimulation(lin, tr, dt=0.01, engine_tau_s=0.3)
    th0, v0 = tr.theta_rad, tr.airspeed_mps
    kp, ki, kd, b = (float(v) for v in x0)

    def gains(k: float) -> dict[str, float]:
        return {"kp": k * kp, "ki": k * ki, "kd": k * kd, "b": b}

    def respond(k: float) -> tuple[np.ndarray, np.ndarray]:
        log = ls.fly(_pitch_autopilot(gains(k), v0), lambda t: {"theta": th0 + PITCH_STEP,
                                                                "airspeed": v0},
                     float(ref_t[-1]))
        return log.time_s, (log.signal("theta") - th0) / PITCH_STEP

    k, err = fit_gain_factor(respond, ref_t, ref_y, bounds=(0.1, 5.0))
    return gains(k), err


def reference_step(duration_s: float = 4.0) -> tuple[np.ndarray, np.ndarray, dict]:
    """The normalised 0.087 rad step response of the reference pitch model."""
    ls, tr, g = reference_pitch_model()
    log = ls.fly(_pitch_autopilot(g, tr.airspeed_mps),
                 lambda t: {"theta": tr.theta_rad + PITCH_STEP,
                            "airspeed": tr.airspeed_mps}, duration_s)
    return log.time_s, (log.signal("theta") - tr.theta_rad) / PITCH_STEP, g


def _crossing_autopilot(tr, pitch: dict[str, float], altitude: dict[str, float],
                        airspeed: dict[str, float]) -> Autopilot:
    """The loop structure of an envelope crossing: altitude hold over the pitch PID, airspeed
    by throttle."""
    lp = PitchAttitude(pitch["kp"], pitch["ki"], pitch["kd"])
    lp.pid.b = pitch["b"]
    return Autopilot([AltitudeHold(altitude["kp"], altitude["ki"], altitude["k_hdot"],
                                   theta_trim=tr.theta_rad,
                                   limit=altitude.get("theta_limit", 0.35)),
                      lp, AirspeedHold(airspeed["kp"], airspeed["ki"],
                                       trim_airspeed=tr.airspeed_mps)])


def airspeed_step_response(lin, tr, pitch: dict[str, float], altitude: dict[str, float],
                           airspeed: dict[str, float], duration_s: float = AIRSPEED_STEP_S
                           ) -> tuple[np.ndarray, np.ndarray]:
    """Normalised response to a 1 m/s airspeed step at constant altitude, on the linear
    model (engine lag 0.3 s) in the crossing's loop structure: (t, (V - V0) / 1 m/s)."""
    from .linear_sim import LinearSimulation
    ls = LinearSimulation(lin, tr, dt=0.01, engine_tau_s=0.3)
    v0, h0 = tr.airspeed_mps, tr.altitude_m
    log = ls.fly(_crossing_autopilot(tr, pitch, altitude, airspeed),
                 lambda t: {"altitude": h0, "airspeed": v0 + 1.0}, duration_s)
    return log.time_s, log.signal("airspeed_mps") - v0


def tune_airspeed_model_following(lin, tr, pitch: dict[str, float],
                                  altitude: dict[str, float], reference: dict[str, float],
                                  ref_t: np.ndarray, ref_y: np.ndarray
                                  ) -> tuple[dict[str, float], float]:
    """Scale the reference throttle PI (the classical airspeed hold) by one factor k so
    that this point's 1 m/s airspeed step follows the reference response ref_y(ref_t) (the
    same PI at 15 m/s, 150 m). The throttle-to-airspeed gain of the plant grows ~2.6x from
    15 to 25 m/s, so fixed gains overshoot 21-25 % at the fast end where the reference
    overshoots 10 %: the factor keeps the loop gain, and with it the response, constant."""
    def respond(k: float) -> tuple[np.ndarray, np.ndarray]:
        return airspeed_step_response(lin, tr, pitch, altitude,
                                      {"kp": k * reference["kp"], "ki": k * reference["ki"]},
                                      float(ref_t[-1]))

    k, err = fit_gain_factor(respond, ref_t, ref_y)
    return {"kp": k * reference["kp"], "ki": k * reference["ki"]}, err


def airspeed_cost(t: np.ndarray, v: np.ndarray, v0: float, v1: float,
                  max_overshoot_pct: float = 5.0, t_step: float | None = None
                  ) -> tuple[float, dict]:
    """The airspeed-step requirement as one number (overshoot limit, 8 s settling; see
    :func:`jsbcub.metrics.requirement_cost`). Used both to design each grid point and to
    score the envelope crossing, step by step."""
    from .metrics import requirement_cost
    return requirement_cost(t, v, v1, v0, max_overshoot_pct, 8.0, 40.0, t_step=t_step)


def reference_airspeed_step(duration_s: float = AIRSPEED_STEP_S
                            ) -> tuple[np.ndarray, np.ndarray, dict]:
    """The normalised 1 m/s airspeed step of the reference: the classical throttle PI at
    15 m/s, 150 m in the crossing's loop structure (classical pitch and altitude loops)."""
    from .linearize import linearize
    from .loops import load_gains
    from .sim import Simulator
    from .trim import trim
    g = load_gains("classical")
    sim = Simulator()
    tr = trim(sim, 15.0, 150.0)
    gv = {k: float(g["airspeed_hold"][k]) for k in ("kp", "ki")}
    t, y = airspeed_step_response(linearize(sim, tr), tr, g["pitch_attitude_pid"],
                                  g["altitude_hold"], gv, duration_s)
    return t, y, gv


def design_schedule_point(airspeed: float, altitude: float,
                          references: dict[str, tuple] | None = None) -> dict:
    """Trim and linearize one grid point, then fit the loop-gain factors of the pitch PID
    and of the airspeed PI so that their responses follow the references (`references`:
    {"pitch": reference_step(), "airspeed": reference_airspeed_step()}, computed here when
    not given). For a worker process."""
    from .linearize import linearize
    from .loops import load_gains
    from .sim import Simulator
    from .trim import TrimError, trim
    sim = Simulator()
    try:
        tr = trim(sim, airspeed=airspeed, altitude=altitude)
    except TrimError as e:
        return {"airspeed_mps": airspeed, "altitude_m": altitude, "ok": False,
                "reason": str(e)}
    refs = references or {"pitch": reference_step(), "airspeed": reference_airspeed_step()}
    ref_t, ref_y, g0 = refs["pitch"]
    lin = linearize(sim, tr)
    g, err = tune_pitch_model_following(lin, tr, np.asarray(ref_t), np.asarray(ref_y),
                                        [g0["kp"], g0["ki"], g0["kd"], g0["b"]])
    alt = load_gains("classical")["altitude_hold"]
    va_t, va_y, gv0 = refs["airspeed"]
    gv, verr = tune_airspeed_model_following(lin, tr, g, alt, gv0, np.asarray(va_t),
                                             np.asarray(va_y))
    t, y = airspeed_step_response(lin, tr, g, alt, gv)
    from .metrics import step_metrics
    ma = step_metrics(t, y, 1.0, 0.0)
    return {"airspeed_mps": airspeed, "altitude_m": altitude, "ok": True, "gains": g,
            "model_rms_error": err, "airspeed_gains": gv,
            "airspeed_model_rms_error": verr,
            "airspeed_achieved_linear": {k: (v if math.isfinite(v) else None)
                                         for k, v in ma.items()}}
