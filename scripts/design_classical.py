"""Design the classical loops of thesis chapter 5 on our linear model; write the gains with
their requirements, method and achieved linear performance to controllers/classical.json.

Method per loop (all on the 12-state linear model at 15 m/s, 150 m, servo 10/(s+10) and
surface travel included, through jsbcub.linear_sim with the same autopilot code that flies
JSBSim):
* single-gain loops (pitch-rate damper, Dutch-roll damper) by root locus: the gain that puts
  the least-damped branch on the required damping line (`gain_for_damping`), locus plotted
  with sgrid design lines;
* multi-gain loops: the structure is fixed (2-DOF PI/PID, PI outer loops), the gains minimise
  the ITAE of the design manoeuvre with penalties where the requirement (overshoot, settling
  time, sideslip) is violated (Nelder-Mead from a root-locus / thesis starting point).

Usage: python scripts/design_classical.py [--out FILE | --install] [--plots DIR]
(default out: runs/design/classical.json; --install replaces controllers/classical.json)
"""

from __future__ import annotations

import math
from pathlib import Path

import control as ct
import numpy as np
from scipy.optimize import minimize

from jsbcub.autopilot import (
    AirspeedHold,
    AirspeedPitchHold,
    AltitudeHold,
    AltitudeHoldThrottle,
    Autopilot,
    FlightPathHold,
    HeadingHold,
    PitchAttitude,
    RollAttitude,
    SideslipHold,
    YawDamper,
)
from jsbcub.design import damp_table, gain_for_damping, siso
from jsbcub.io import write_json
from jsbcub.linear_sim import LinearSimulation
from jsbcub.linearize import linearize
from jsbcub.metrics import requirement_cost
from jsbcub.plots import plot_root_locus
from jsbcub.provenance import provenance
from jsbcub.schedule import tune_pitch_pid
from jsbcub.scriptargs import artifact_path, script_parser
from jsbcub.sim import Simulator
from jsbcub.trim import trim

ARTIFACT = "controllers/classical.json"
SERVO = ct.tf([10.0], [1.0, 10.0])
ENGINE_TAU_S = 0.3      # RPM time constant measured on the JSBSim engine (aircraft README)
THETA_LIMIT = 0.35      # rad: altitude-hold pitch command limit (climb at ~4 m/s, alpha < 6 deg)
TURN_ROLL_RATE = 0.25   # rad/s: roll-rate limit in heading changes; faster roll-in raises the
                        # adverse-yaw sideslip above 2 deg on this aircraft


def _opt(fun, x0: list[float], scale: list[float]) -> np.ndarray:
    x0 = np.asarray(x0, float)
    s = np.asarray(scale, float)
    res = minimize(lambda z: fun(z * s), x0 / s, method="Nelder-Mead",
                   options={"xatol": 1e-3, "fatol": 1e-6, "maxfev": 300})
    return res.x * s


def design(out: Path, plots: Path) -> dict:
    sim = Simulator()
    tr = trim(sim, 15.0, 150.0)
    lin = linearize(sim, tr)
    ls = LinearSimulation(lin, tr, dt=0.01, engine_tau_s=ENGINE_TAU_S)
    th0, v0, h0 = tr.theta_rad, tr.airspeed_mps, tr.altitude_m
    loops: dict[str, dict] = {}

    # -- pitch-rate damper (root locus) ---------------------------------------------------
    Gq = siso(lin.longitudinal, "q", "elevator")
    kq = gain_for_damping(-Gq, 0.90, k_max=10.0, wn_min=3.0)
    sp_servo = [d for d in damp_table(ct.feedback(Gq * SERVO, kq, sign=1))
                if d["wn_radps"] > 3 and d["pole_im"] > 0]
    plot_root_locus(-Gq * SERVO, plots / "rlocus_pitch_rate_damper.png", k_design=kq,
                    title="q -> elevator (with servo)", wns=(5, 10, 20, 30))
    loops["pitch_rate_damper"] = {
        "gains": {"kq": kq}, "requirement": "short-period damping 0.9 on the airframe "
        "(thesis sec. 5.2, Kq 0.08)", "method": "root locus, gain_for_damping(zeta=0.9)",
        "achieved": {"sp_zeta_with_servo": sp_servo[0]["zeta"] if sp_servo else None,
                     "sp_zeta_open_loop": [d["zeta"] for d in damp_table(Gq)
                                           if d["wn_radps"] > 3][0]},
        "note": "with the 10 rad/s servo in the loop the q feedback lowers the short-period "
                "damping; the airframe's own 0.83 already meets the requirement"}

    # -- pitch attitude PI and PID (2-DOF): jsbcub.schedule.tune_pitch_pid ----------------
    for name, kd_on, x0 in (("pitch_attitude_pi", False, [-6.0, -15.0, 0.0, 0.5]),
                            ("pitch_attitude_pid", True, [-8.0, -20.0, -0.3, 0.5])):
        g, m = tune_pitch_pid(lin, tr, x0, kd_on=kd_on)
        loops[name] = {"gains": g, "requirement": "0.087 rad pitch step: settling (2 %) "
                       "<= 1.5 s (designed to 1.0 s), overshoot <= 10 % (designed to 5 %)",
                       "method": "2-DOF PID structure, ITAE minimised on the linear model "
                                 "with requirement penalties", "achieved_linear": m}

    # -- airspeed hold with throttle ------------------------------------------------------
    pitch = loops["pitch_attitude_pid"]["gains"]

    def pitch_loop():
        lp = PitchAttitude(pitch["kp"], pitch["ki"], pitch["kd"])
        lp.pid.b = pitch["b"]
        return lp

    def speed_cost(z):
        ap = Autopilot([pitch_loop(), AirspeedHold(z[0], z[1], trim_airspeed=v0)])
        log = ls.fly(ap, lambda t: {"theta": th0, "airspeed": v0 + 1.0}, 20.0)
        return requirement_cost(log.time_s, log.signal("airspeed_mps"), v0 + 1.0, v0,
                                5.0, 8.0, 40.0)

    z = _opt(lambda z: speed_cost(z)[0], [0.05, 0.02], [0.05, 0.02])
    loops["airspeed_hold"] = {"gains": {"kp": z[0], "ki": z[1]},
                              "requirement": "1 m/s airspeed step at constant pitch: "
                              "settling <= 8 s, overshoot <= 5 %", "method": "PI, ITAE "
                              "minimised (engine lag 0.3 s in the model)",
                              "achieved_linear": speed_cost(z)[1]}
    speed = loops["airspeed_hold"]["gains"]

    # -- altitude hold with elevator over the pitch loop ----------------------------------
    def alt_cost(z):
        ap = Autopilot([AltitudeHold(z[0], z[1], z[2], theta_trim=th0, limit=THETA_LIMIT),
                        pitch_loop(),
                        AirspeedHold(speed["kp"], speed["ki"], trim_airspeed=v0)])
        log = ls.fly(ap, lambda t: {"altitude": h0 + 20.0, "airspeed": v0}, 40.0)
        return requirement_cost(log.time_s, log.signal("altitude_m"), h0 + 20.0, h0,
                                3.0, 15.0, 80.0)

    z = _opt(lambda z: alt_cost(z)[0], [0.02, 0.002, 0.05], [0.01, 0.002, 0.05])
    loops["altitude_hold"] = {"gains": {"kp": z[0], "ki": z[1], "k_hdot": z[2],
                                        "theta_limit": THETA_LIMIT},
                              "requirement": "20 m altitude step: settling <= 15 s, "
                              "overshoot <= 3 %, pitch command within +/-20 deg",
                              "method": "PI on altitude + climb-rate damping, ITAE minimised",
                              "achieved_linear": alt_cost(z)[1]}

    # -- flight-path angle hold over the pitch loop (feedforward + PI) --------------------
    g_step = math.radians(3.0)

    def fpa_cost(z):
        ap = Autopilot([FlightPathHold(z[0], z[1], theta_trim=th0), pitch_loop(),
                        AirspeedHold(speed["kp"], speed["ki"], trim_airspeed=v0)])
        log = ls.fly(ap, lambda t: {"gamma": g_step, "airspeed": v0}, 15.0)
        gam = log.signal("theta") - log.signal("alpha_rad")
        return requirement_cost(log.time_s, gam, g_step, 0.0, 5.0, 4.0, 30.0)

    z = _opt(lambda z: fpa_cost(z)[0], [0.2, 0.1], [0.1, 0.1])
    loops["flight_path_hold"] = {"gains": {"kp": z[0], "ki": z[1]},
                                 "requirement": "3 deg flight-path step: settling <= 4 s, "
                                 "overshoot <= 5 %", "method": "theta_ref = theta_trim + "
                                 "gamma_ref + PI(gamma error), ITAE minimised",
                                 "achieved_linear": fpa_cost(z)[1]}

    # -- altitude hold with throttle, airspeed with elevator (thesis's alternative) -------
    def alt_thr_cost(z):
        ap = Autopilot([AirspeedPitchHold(z[2], z[3], theta_trim=th0, trim_airspeed=v0),
                        pitch_loop(), AltitudeHoldThrottle(z[0], z[1])])
        log = ls.fly(ap, lambda t: {"altitude": h0 + 20.0, "airspeed": v0}, 60.0)
        dv = float(np.max(np.abs(log.signal("airspeed_mps") - v0)))
        cost, m = requirement_cost(log.time_s, log.signal("altitude_m"), h0 + 20.0, h0,
                                   5.0, 30.0, 120.0, extra=((dv - 1.0) / 1.0,))
        return cost, {**m, "max_airspeed_dev_mps": dv}

    z = _opt(lambda z: alt_thr_cost(z)[0], [0.02, 0.002, -0.05, -0.01],
             [0.01, 0.002, 0.05, 0.01])
    loops["altitude_hold_throttle"] = {
        "gains": {"kp": z[0], "ki": z[1], "kv_theta": z[2], "kiv_theta": z[3]},
        "requirement": "20 m altitude step by throttle (authority -0.15..+0.35) with the "
                       "airspeed held by the elevator: settling <= 30 s, overshoot <= 5 %, "
                       "airspeed within 1 m/s",
        "method": "PI altitude -> throttle, PI airspeed -> theta reference, ITAE minimised",
        "achieved_linear": alt_thr_cost(z)[1]}

    # -- Dutch-roll (yaw) damper: washout r -> rudder, root locus -------------------------
    Gr = siso(lin.lateral, "r", "rudder")
    W = ct.tf([1.0, 0.0], [1.0, 1.0])
    kr = gain_for_damping(-Gr * SERVO * W, 0.55, k_max=20.0, wn_min=2.0)
    cl = ct.feedback(Gr * SERVO, kr * W, sign=1)
    dr = [d for d in damp_table(cl) if 2 < d["wn_radps"] < 15 and d["pole_im"] > 0]
    plot_root_locus(-Gr * SERVO * W, plots / "rlocus_dutch_roll_damper.png", k_design=kr,
                    title="washout r -> rudder (with servo)", wns=(2, 5, 10))
    ks = gain_for_damping(-Gr * SERVO, 0.35, k_max=20.0, wn_min=2.0)
    dr_static = [d for d in damp_table(ct.feedback(Gr * SERVO, ks, sign=1))
                 if 2 < d["wn_radps"] < 15 and d["pole_im"] > 0]
    loops["yaw_damper_static"] = {"gains": {"k": ks, "cutoff": 0.0},
                                  "requirement": "Dutch-roll damping > 0.35 (thesis yaw "
                                  "damper target)", "method": "root locus, static r -> rudder"
                                  " gain, gain_for_damping(zeta=0.35)",
                                  "achieved_linear": {"dutch_roll": dr_static},
                                  "note": "a static gain also opposes steady turns; the "
                                          "washout version (yaw_damper) is flown"}
    loops["yaw_damper"] = {"gains": {"k": kr, "cutoff": 1.0},
                           "requirement": "Dutch-roll damping >= 0.5 on the linear model",
                           "method": "root locus, gain_for_damping(zeta=0.55) with washout "
                                     "s/(s+1)", "achieved_linear": {"dutch_roll": dr}}

    # -- roll attitude: phi -> p command -> aileron, yaw damper inside ---------------------
    yd = loops["yaw_damper"]["gains"]

    def roll_cost(z):
        ap = Autopilot([RollAttitude(z[0], z[1], z[2]), YawDamper(yd["k"], yd["cutoff"])])
        log = ls.fly(ap, lambda t: {"phi": math.radians(20)}, 6.0)
        return requirement_cost(log.time_s, log.signal("phi"), math.radians(20), 0.0,
                                5.0, 1.5, 12.0)

    z = _opt(lambda z: roll_cost(z)[0], [3.0, 0.5, -0.2], [1.0, 0.5, 0.1])
    loops["roll_attitude"] = {"gains": {"k_phi": z[0], "ki_phi": z[1], "k_p": z[2]},
                              "requirement": "20 deg bank step: settling <= 1.5 s, "
                              "overshoot <= 5 %", "method": "P/PI outer, P inner on roll "
                              "rate, ITAE minimised", "achieved_linear": roll_cost(z)[1]}
    ro = loops["roll_attitude"]["gains"]

    # -- heading hold with coordinated turns -----------------------------------------------
    target = math.radians(90)

    def head_cost(z):
        ap = Autopilot([HeadingHold(z[0], z[1]),
                        RollAttitude(ro["k_phi"], ro["ki_phi"], ro["k_p"],
                                     p_limit=TURN_ROLL_RATE),
                        SideslipHold(z[2], z[3]), YawDamper(yd["k"], yd["cutoff"]),
                        AltitudeHold(*[loops["altitude_hold"]["gains"][k] for k in
                                       ("kp", "ki", "k_hdot")], theta_trim=th0,
                                     limit=THETA_LIMIT),
                        pitch_loop(), AirspeedHold(speed["kp"], speed["ki"],
                                                   trim_airspeed=v0)])
        log = ls.fly(ap, lambda t: {"heading": target, "altitude": h0, "airspeed": v0}, 25.0)
        beta = float(np.max(np.abs(log.signal("beta_rad"))))
        cost, m = requirement_cost(log.time_s, log.signal("psi"), target, 0.0, 3.0, 12.0,
                                   50.0, extra=((beta - math.radians(1.5)) /
                                                math.radians(1.5),))
        return cost, {**m, "max_abs_beta_rad": beta}

    z = _opt(lambda z: head_cost(z)[0], [1.0, 0.0, 1.0, 0.5], [0.5, 0.05, 0.5, 0.5])
    loops["heading_hold"] = {"gains": {"kp": z[0], "ki": z[1], "k_beta": z[2],
                                       "ki_beta": z[3], "bank_limit": math.radians(30),
                                       "roll_rate_limit": TURN_ROLL_RATE},
                             "requirement": "90 deg heading change: overshoot <= 3 % "
                             "(< 5 deg), |beta| <= 1.5 deg, settling <= 12 s",
                             "method": "PI heading -> bank, PI sideslip -> rudder, ITAE "
                                       "minimised", "achieved_linear": head_cost(z)[1]}

    doc = {"provenance": provenance(extra={
               "made_by": "scripts/design_classical.py",
               "trim": {"airspeed_mps": v0, "altitude_m": h0},
               "servo": "10/(s+10)", "engine_tau_s": ENGINE_TAU_S}),
           "trim": {"theta_rad": th0, "airspeed_mps": v0, "altitude_m": h0},
           "loops": loops}
    write_json(out, _jsonable(doc))
    return doc


def _jsonable(x):
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def main() -> None:
    ap = script_parser(__doc__, artifact=ARTIFACT, default_out="runs/design/classical.json")
    ap.add_argument("--plots", default="runs/design/plots",
                    help="folder of the root-locus figures (default runs/design/plots)")
    a = ap.parse_args()
    out = artifact_path(a, ARTIFACT)
    doc = design(out, Path(a.plots))
    for name, lp in doc["loops"].items():
        print(f"{name:<20} " + ", ".join(f"{k} {v:.4g}" for k, v in lp["gains"].items()))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
