"""Trim of the nonlinear JSBSim model by our own solver (scipy least squares).

Flight conditions: straight and level, steady climb or descent (flight-path angle gamma)
and the steady coordinated turn (turn rate psidot, zero sideslip). The unknowns are

  straight flight: alpha, beta, throttle, elevator, aileron, rudder   (phi = 0)
  turning flight:  alpha, phi,  throttle, elevator, aileron, rudder   (beta = 0)

and the six residuals are the body-axis accelerations [udot vdot wdot pdot qdot rdot].
Theta follows from the rate-of-climb constraint and p, q, r from the turn rate
(Stevens & Lewis, Aircraft Control and Simulation, sec. 3.6). The engine is at its steady
RPM in every evaluation (:meth:`Simulator.settle_engine`), so JSBSim's propeller-RPM search
of its built-in trim is never used.

All quantities SI and radians.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.optimize import least_squares

from .errors import InputError
from .sim import Simulator

__all__ = ["TrimError", "TrimResult", "trim", "trim_state"]

_G = 9.80665
ALPHA_MIN = math.radians(-10.0)
# Actuator travel of the FCS (aircraft/j3cub/Systems/j3cub_fcs.xml), rad.
SURFACE_LIMITS = {"elevator": 0.4363, "aileron": 0.3491, "rudder": 0.5236}
LINEAR_TOL = 1e-3      # m/s^2
ANGULAR_TOL = 1e-3     # rad/s^2


class TrimError(InputError, RuntimeError):
    """No trim exists (or none was found) for the requested condition; says why. An
    InputError (exit 2): the requested trim point is the input at fault."""


@dataclass
class TrimResult:
    """A trimmed flight condition (SI, rad)."""

    airspeed_mps: float
    altitude_m: float
    gamma_rad: float
    turn_rate_radps: float
    alpha_rad: float
    beta_rad: float
    theta_rad: float
    phi_rad: float
    throttle: float
    elevator_rad: float
    aileron_rad: float
    rudder_rad: float
    thrust_n: float
    lift_n: float
    drag_n: float
    weight_n: float
    rpm: float
    residuals: dict[str, float]
    state: np.ndarray = field(repr=False)
    inputs: np.ndarray = field(repr=False)
    evaluations: int = 0

    def to_dict(self) -> dict:
        """JSON-ready mapping (arrays as lists)."""
        d = asdict(self)
        d["state"] = self.state.tolist()
        d["inputs"] = self.inputs.tolist()
        return d

    def summary(self) -> dict:
        """The operating point as reported (``jsbcub trim --json``, model.json): SI, rad."""
        return {"airspeed_mps": self.airspeed_mps, "altitude_m": self.altitude_m,
                "alpha_rad": self.alpha_rad, "theta_rad": self.theta_rad,
                "throttle": self.throttle, "elevator_rad": self.elevator_rad,
                "aileron_rad": self.aileron_rad, "rudder_rad": self.rudder_rad,
                "thrust_n": self.thrust_n, "lift_n": self.lift_n, "drag_n": self.drag_n,
                "rpm": self.rpm, "residuals": dict(self.residuals)}


def _theta_from_gamma(alpha: float, beta: float, phi: float, gamma: float) -> float:
    """Rate-of-climb constraint: theta such that the flight-path angle is gamma."""
    a = math.cos(alpha) * math.cos(beta)
    b = math.sin(phi) * math.sin(beta) + math.cos(phi) * math.sin(alpha) * math.cos(beta)
    sg = math.sin(gamma)
    disc = a * a - sg * sg + b * b
    if disc < 0:
        raise TrimError(f"flight-path angle {gamma:.3f} rad is not reachable at "
                        f"alpha {alpha:.3f}, beta {beta:.3f} rad")
    return math.atan2(a * b + sg * math.sqrt(disc), a * a - sg * sg)


def trim_state(airspeed: float, altitude: float, alpha: float, beta: float, phi: float,
               gamma: float = 0.0, turn_rate: float = 0.0, psi: float = 0.0) -> np.ndarray:
    """The 12-state vector of a steady flight condition (no wind)."""
    theta = _theta_from_gamma(alpha, beta, phi, gamma)
    x = np.zeros(12)
    x[2] = -altitude
    x[3] = airspeed * math.cos(alpha) * math.cos(beta)
    x[4] = airspeed * math.sin(beta)
    x[5] = airspeed * math.sin(alpha) * math.cos(beta)
    x[6], x[7], x[8] = phi, theta, psi
    x[9] = -turn_rate * math.sin(theta)
    x[10] = turn_rate * math.sin(phi) * math.cos(theta)
    x[11] = turn_rate * math.cos(phi) * math.cos(theta)
    return x


def trim(sim: Simulator, airspeed: float = 15.0, altitude: float = 150.0,
         gamma: float = 0.0, turn_rate: float = 0.0) -> TrimResult:
    """Trim `sim` at the given airspeed (m/s), altitude (m), flight-path angle (rad) and
    turn rate (rad/s, positive to the right). Leaves `sim` at the trimmed state with the
    trim values in the FCS trim channels and zero pilot commands.

    Raises TrimError naming the reason when no trim exists: below the stall speed (alpha
    at CLmax), beyond full throttle, a control surface at its travel limit."""
    for name, val in (("airspeed", airspeed), ("altitude", altitude), ("gamma", gamma),
                      ("turn_rate", turn_rate)):
        if not math.isfinite(val):
            raise TrimError(f"{name} = {val!r} is not a finite number")
    if airspeed <= 0.0:
        raise TrimError(f"airspeed = {airspeed} m/s must be positive")
    from .schema import LIMITS
    lo, hi = LIMITS["altitude_m"]
    if not (lo <= altitude <= hi):
        raise TrimError(f"altitude = {altitude} m is outside the model's range "
                        f"{lo:g}..{hi:g} m")
    if abs(gamma) >= math.radians(30):
        raise TrimError(f"gamma = {gamma:.3f} rad is beyond +/-30 deg")

    alpha_stall = sim["aero/param/alpha_stall"]
    turning = turn_rate != 0.0
    # unknowns z = [alpha, beta_or_phi, throttle, elevator, aileron, rudder]
    lo = np.array([ALPHA_MIN, -math.radians(70 if turning else 20), 0.0,
                   -SURFACE_LIMITS["elevator"], -SURFACE_LIMITS["aileron"],
                   -SURFACE_LIMITS["rudder"]])
    hi = -lo
    hi[0], hi[2], lo[2] = alpha_stall, 1.0, 0.0
    rho_isa = 1.225 * (1.0 - 2.25577e-5 * altitude) ** 4.2559   # initial guess only
    qs = 0.5 * rho_isa * airspeed**2 * sim["metrics/Sw-sqft"] * 0.09290304
    weight = sim["inertia/weight-lbs"] * 4.4482216152605
    cla = sim["aero/param/CLalpha"]
    cl0 = sim["aero/param/CL0"]
    alpha0 = float(np.clip((weight / max(qs, 1e-6) - cl0) / cla, lo[0], hi[0] * 0.9))
    z0 = np.array([alpha0, 0.0, 0.3, 0.0, 0.0, 0.0])
    scale = np.array([1.0, 1.0, 1.0, 1.0, 10.0, 10.0])  # rad/s^2 weighted as m/s^2
    count = [0]

    def unpack(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        alpha, b_or_p = z[0], z[1]
        beta, phi = (0.0, b_or_p) if turning else (b_or_p, 0.0)
        x = trim_state(airspeed, altitude, alpha, beta, phi, gamma, turn_rate)
        return x, np.array([z[2], z[3], z[4], z[5]])

    def residual(z: np.ndarray) -> np.ndarray:
        count[0] += 1
        x, u = unpack(z)
        xd = sim.evaluate(x, u)
        r = xd[3:12:1][[0, 1, 2, 6, 7, 8]]
        if not np.all(np.isfinite(r)):
            return np.full(6, 1e6)
        return r * scale

    sol = least_squares(residual, z0, bounds=(lo, hi), x_scale=np.array(
        [0.05, 0.05, 0.1, 0.05, 0.05, 0.05]), xtol=1e-14, ftol=1e-14, gtol=1e-14,
        max_nfev=400, method="trf")
    z = sol.x
    x, u = unpack(z)
    xd = sim.evaluate(x, u)
    res = {"udot_mps2": xd[3], "vdot_mps2": xd[4], "wdot_mps2": xd[5],
           "pdot_radps2": xd[9], "qdot_radps2": xd[10], "rdot_radps2": xd[11]}
    lin_ok = max(abs(xd[3]), abs(xd[4]), abs(xd[5])) < LINEAR_TOL
    ang_ok = max(abs(xd[9]), abs(xd[10]), abs(xd[11])) < ANGULAR_TOL
    if not (lin_ok and ang_ok):
        raise TrimError(_why(z, lo, hi, airspeed, altitude, res, turning))
    f = sim.forces()
    sim.set_trims(u)
    sim.set_inputs((0.0, 0.0, 0.0, 0.0))
    sim.start_flight()
    return TrimResult(
        airspeed_mps=airspeed, altitude_m=altitude, gamma_rad=gamma,
        turn_rate_radps=turn_rate, alpha_rad=float(z[0]),
        beta_rad=0.0 if turning else float(z[1]), theta_rad=float(x[7]),
        phi_rad=float(z[1]) if turning else 0.0, throttle=float(u[0]),
        elevator_rad=float(u[1]), aileron_rad=float(u[2]), rudder_rad=float(u[3]),
        thrust_n=f["thrust_n"], lift_n=f["lift_n"], drag_n=f["drag_n"],
        weight_n=f["weight_n"], rpm=f["rpm"], residuals={k: float(v) for k, v in res.items()},
        state=x, inputs=u, evaluations=count[0])


def _why(z: np.ndarray, lo: np.ndarray, hi: np.ndarray, airspeed: float, altitude: float,
         res: dict[str, float], turning: bool) -> str:
    at = f"at {airspeed:g} m/s, {altitude:g} m"
    worst = max(res, key=lambda k: abs(res[k]))
    tail = f" (largest residual {worst} = {res[worst]:.3g})"
    tol = 2e-3 * (hi - lo)
    near = z >= hi - tol
    near_lo = z <= lo + tol
    if near[0] or (res["wdot_mps2"] > 0 and near_lo[3]):
        return (f"no trim {at}: below the stall speed, not enough lift (alpha "
                f"{z[0]:.3f} rad of stall angle {hi[0]:.3f} rad, elevator {z[3]:.3f} rad "
                f"of travel {lo[3]:.3f} rad)" + tail)
    if near[2] or (z[2] > 0.97 and res["udot_mps2"] < 0):
        return (f"no trim {at}: beyond full throttle, the thrust at throttle 1 is less than "
                f"the drag (above the maximum level speed)" + tail)
    if near_lo[2] and res["udot_mps2"] > 0:
        return (f"no trim {at}: even at idle the thrust exceeds the drag" + tail)
    if near_lo[0]:
        return f"no trim {at}: alpha reached its lower limit {lo[0]:.3f} rad" + tail
    names = ["alpha", "phi" if turning else "beta", "throttle", "elevator", "aileron",
             "rudder"]
    for i in (3, 4, 5, 1):
        if near[i] or near_lo[i]:
            return (f"no trim {at}: {names[i]} at its travel limit "
                    f"{z[i]:.3f} rad" + tail)
    return f"no trim {at}: the solver did not converge" + tail
