"""Design the classical loops of thesis chapter 5 on our linear model; write the gains with
their requirements, method and achieved linear performance to controllers/classical.json.

Method per loop (all on the 12-state linear model at 15 m/s, 150 m, servo 10/(s+10),
engine lag 0.3 s, through the same autopilot loop objects that fly JSBSim):
* every loop is designed on its root locus: L(s) = C0(s) P(s) with the inner loops closed,
  built from the loop objects (jsbcub.loop_design.loop_transfer on the closed-loop
  interconnection of jsbcub.flying_qualities), C0 the compensator shape fixed by a stated
  rule (PI zero at sigma/2, PID/climb-rate zero at 4 sigma, sigma = 4 / settling time),
  the loop gain K read off the locus rlocfind-style: the locus point nearest the
  intersection of the requirement's zeta line (overshoot limit) and sigma line
  (jsbcub.design.gain_nearest); damping-only loops (pitch-rate damper, yaw dampers) by the
  gain that puts the least-damped branch on the zeta line (gain_for_damping). Loops with
  an inner loop of their own (roll rate, sideslip, airspeed-by-pitch) design it first on
  its own locus (an `_inner` figure);
* multi-gain loops are then refined: Nelder-Mead on the ITAE of the design manoeuvre with
  requirement penalties, STARTING FROM the root-locus gains; when the refined gains cost
  more than the committed ones in the same context, the committed ones are kept (a note);
* both gain sets are flown on JSBSim on the loop's design manoeuvre (`flown_nonlinear`).
Each loop's `root_locus` record: gains, the chosen closed-loop poles ([re, im]), zeta and
sigma lines, K, the shape, its L(s) (num, den) and figure; `gains` stays the refined set
that every downstream flight uses. Figures: rlocus_<loop>.png with tracked branches
(jsbcub.design.track_branches), the design lines, the root-locus poles (red squares) and the
refined design's poles (blue diamonds).

--aircraft NAME designs the same loops, by the same rules, on another aircraft's linear model
(e.g. j3cub_geometry, the geometry twin): its gain set is controllers/classical_NAME.json,
which a scenario flies with ``gains = "classical_NAME"`` (the autopilot adapted to that
aircraft).

Usage: python scripts/design_classical.py [--aircraft NAME] [--out FILE | --install]
       [--plots DIR]
(default out: runs/design/classical.json; --install replaces controllers/classical.json, or
controllers/classical_NAME.json for --aircraft NAME other than j3cub)
"""

from __future__ import annotations

import json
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
    PitchRateDamper,
    RollAttitude,
    SideslipHold,
    YawDamper,
)
from jsbcub.design import (
    closed_loop_poles,
    damp_table,
    design_point,
    gain_for_damping,
    gain_nearest,
    siso,
    track_branches,
    zeta_for_overshoot,
)
from jsbcub.flight import fly
from jsbcub.io import write_json
from jsbcub.kernel import start_at
from jsbcub.linear_sim import LinearSimulation
from jsbcub.linearize import linearize
from jsbcub.loop_design import closed_loop_eigenvalues, loop_transfer, scaled
from jsbcub.metrics import requirement_cost
from jsbcub.plots import plot_root_locus
from jsbcub.provenance import provenance
from jsbcub.schedule import PITCH_STEP, tune_pitch_pid
from jsbcub.scriptargs import artifact_path, script_parser
from jsbcub.sim import SimulationDiverged, Simulator
from jsbcub.trim import trim

ARTIFACT = "controllers/classical.json"


def artifact_for(aircraft: str) -> str:
    """The committed gain file of the design on `aircraft`."""
    return ARTIFACT if aircraft == "j3cub" else f"controllers/classical_{aircraft}.json"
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


def _committed(artifact: str) -> dict:
    """The loops of the committed gain file (the previous design), {} if absent: a
    refinement that ends worse than the previous gains keeps those."""
    p = Path(__file__).resolve().parents[1] / artifact
    try:
        return json.loads(p.read_text())["loops"]
    except (OSError, ValueError, KeyError):
        return {}


def _pairs(poles) -> list[list[float]]:
    return [[float(p.real), float(p.imag)] for p in poles]


class _Designer:
    """Root-locus design of one loop, its refinement, both flown on JSBSim."""

    def __init__(self, sim, tr, lin, ls, plots: Path, artifact: str) -> None:
        self.sim, self.tr, self.lin, self.ls, self.plots = sim, tr, lin, ls, plots
        self.committed = _committed(artifact)
        # on another aircraft the refinement also starts from j3cub's design (the autopilot
        # being adapted), and keeps whichever start ends cheaper
        self.baseline = _committed(ARTIFACT) if artifact != ARTIFACT else {}

    def locus(self, build, shape: dict, keys: tuple[str, ...], zeta: float,
              sigma: float | None, target: complex | None = None, wn_min: float = 0.0,
              L=None):
        """L(s) of the loop, K at the design point (zeta line x sigma line, or the damping
        line alone when sigma is None), the chosen closed-loop poles."""
        given = L is not None
        L = L if given else loop_transfer(self.lin, self.tr, build, shape, keys)
        br = track_branches(L, k_max=1e4)
        if sigma is None and target is None:
            k = gain_for_damping(L, zeta, k_max=1e4, wn_min=wn_min)
            p = closed_loop_poles(L, k)
            cand = [q for q in p if abs(q) > wn_min and q.imag > 0]
            s_chosen = min(cand, key=lambda q: -q.real / abs(q))
        else:
            st = target if target is not None else design_point(zeta, sigma)
            k, s_chosen = gain_nearest(L, st, branches=br)
        g = scaled(shape, k, keys)
        # the chosen pole (and its conjugate) from the full closed loop's eigenvalues
        eig = closed_loop_poles(L, k) if given else \
            closed_loop_eigenvalues(self.lin, self.tr, build(g))
        q = complex(eig[np.argmin(np.abs(eig - s_chosen))])
        poles = [q] if abs(q.imag) < 1e-9 else [q, q.conjugate()]
        return {"L": L, "branches": br, "k": k, "gains": g, "poles": poles}

    def flown(self, build, gains: dict, refs, duration: float, measure) -> dict:
        start_at(self.sim, self.tr.state, self.tr.inputs)
        try:
            log = fly(self.sim, duration, autopilot=build(gains), references=refs)
        except SimulationDiverged as e:
            return {"diverged": str(e)}
        return measure(log)[1]

    def figure(self, name: str, rl: dict, zeta: float, sigma: float | None, title: str,
               refined: dict | None = None, build=None, keys=(), radius: float = 0.0) -> str:
        ref_poles = None
        if refined is not None and build is not None:
            Lr = loop_transfer(self.lin, self.tr, build, refined, keys)
            ref_poles = closed_loop_poles(Lr, 1.0)
        p0 = rl["poles"][0]
        r = radius or 2.5 * max(abs(p0), sigma or 0.0)
        wns = [w for w in (0.1, 0.2, 0.5, 1, 2, 5, 10, 20, 50) if w < r][-4:]
        path = self.plots / f"rlocus_{name}.png"
        plot_root_locus(rl["L"], path, k_design=rl["k"], title=title, wns=wns or (r / 2,),
                        xlim=(-r, 0.35 * r), ylim=(-r, r), zeta_line=zeta, sigma_line=sigma,
                        refined_poles=ref_poles, branches=rl["branches"],
                        zetas=(0.3, 0.5, 0.7, 0.9))
        return str(path)

    def record(self, rl: dict, zeta: float, sigma: float | None, shape_text: str,
               figure: str) -> dict:
        num, den = (np.atleast_1d(np.squeeze(np.asarray(x[0][0], float))).tolist()
                    for x in (rl["L"].num, rl["L"].den))
        return {"gains": rl["gains"], "poles": _pairs(rl["poles"]), "zeta_line": zeta,
                "open_loop": {"num": num, "den": den},
                "sigma_line": sigma, "k": rl["k"], "shape": shape_text, "figure":
                Path(figure).name}

    def keep_better(self, name: str, gains: dict, cost_fn, to_x) -> tuple[dict, str | None]:
        """The refined gains, or the committed ones when those cost less here."""
        old = self.committed.get(name, {}).get("gains")
        if not old or set(old) != set(gains):
            return gains, None
        c_new, c_old = cost_fn(to_x(gains)), cost_fn(to_x(old))
        if c_old < c_new:
            return dict(old), (f"the refinement from the root-locus start ended at cost "
                               f"{c_new:.4g}, the committed gains cost {c_old:.4g} here: "
                               f"the committed gains are kept")
        return gains, None


def design(out: Path, plots: Path, aircraft: str = "j3cub") -> dict:
    sim = Simulator(aircraft=aircraft)
    tr = trim(sim, 15.0, 150.0)
    lin = linearize(sim, tr)
    ls = LinearSimulation(lin, tr, dt=0.01, engine_tau_s=ENGINE_TAU_S)
    th0, v0, h0 = tr.theta_rad, tr.airspeed_mps, tr.altitude_m
    D = _Designer(sim, tr, lin, ls, plots, artifact_for(aircraft))
    loops: dict[str, dict] = {}
    z5, z3 = zeta_for_overshoot(5.0), zeta_for_overshoot(3.0)

    # -- pitch-rate damper (root locus) ---------------------------------------------------
    def b_q(g):
        return Autopilot([PitchRateDamper(g["kq"])])
    Gq = siso(lin.longitudinal, "q", "elevator")
    rl = D.locus(b_q, {"kq": 1.0}, ("kq",), 0.90, None, wn_min=3.0, L=-Gq)
    kq = rl["k"]
    sp_servo = [d for d in damp_table(ct.feedback(Gq * SERVO, kq, sign=1))
                if d["wn_radps"] > 3 and d["pole_im"] > 0]
    fig = D.figure("pitch_rate_damper", rl, 0.90, None, "q -> elevator (airframe, as the thesis)",
                   radius=36.0)
    pitch_step_refs = {"theta": th0 + PITCH_STEP, "airspeed": v0}

    def m_q(log):
        return requirement_cost(log.time_s, log.signal("theta"), th0 + PITCH_STEP, th0,
                                10.0, 1.5, 4.0)
    fl = D.flown(lambda g: Autopilot([PitchAttitude(-8.0, -20.0, 0.0, kq=g["kq"]),
                                      AirspeedHold(0.05, 0.02, trim_airspeed=v0)]),
                 {"kq": kq}, lambda t: pitch_step_refs, 4.0, m_q)
    loops["pitch_rate_damper"] = {
        "gains": {"kq": kq}, "requirement": "short-period damping 0.9 on the airframe "
        "(thesis sec. 5.2, Kq 0.08)", "method": "root locus, gain_for_damping(zeta=0.9)",
        "achieved": {"sp_zeta_with_servo": sp_servo[0]["zeta"] if sp_servo else None,
                     "sp_zeta_open_loop": [d["zeta"] for d in damp_table(Gq)
                                           if d["wn_radps"] > 3][0]},
        "root_locus": D.record(rl, 0.90, None, "K q (static) on the airframe's q/elevator "
                              "without the servo (the thesis's design)", fig),
        "flown_nonlinear": {"manoeuvre": "0.087 rad pitch step under PitchAttitude(-8, -20)"
                            " with the damper inside", "root_locus": fl, "refined": fl},
        "note": "with the 10 rad/s servo in the loop the q feedback lowers the short-period "
                "damping; the airframe's own 0.83 already meets the requirement"}

    # -- pitch attitude PI and PID (2-DOF): jsbcub.schedule.tune_pitch_pid ----------------
    sig_p = 4.0 / 1.0

    def b_pitch(g):
        lp = PitchAttitude(g["kp"], g["ki"], g["kd"])
        lp.pid.b = g["b"]
        return Autopilot([lp, AirspeedHold(0.05, 0.02, trim_airspeed=v0)])

    def m_pitch(log):
        return requirement_cost(log.time_s, log.signal("theta"), th0 + PITCH_STEP, th0,
                                5.0, 1.0, 10.0)
    for name, kd_on in (("pitch_attitude_pi", False), ("pitch_attitude_pid", True)):
        shape = {"kp": -1.0, "ki": -sig_p / 2, "kd": -1.0 / (4 * sig_p) if kd_on else 0.0,
                 "b": 0.5}
        keys = ("kp", "ki", "kd") if kd_on else ("kp", "ki")
        rl = D.locus(b_pitch, shape, keys, z5, sig_p)
        g0 = rl["gains"]
        g, m = tune_pitch_pid(lin, tr, [g0["kp"], g0["ki"], g0["kd"], g0["b"]], kd_on=kd_on)
        note = None
        old = D.committed.get(name, {}).get("gains")
        if old:
            ls_old = _pitch_linear_cost(ls, b_pitch, old, th0, v0)
            ls_new = _pitch_linear_cost(ls, b_pitch, g, th0, v0)
            if ls_old < ls_new:
                note = (f"the refinement from the root-locus start ended at cost "
                        f"{ls_new:.4g}, the committed gains cost {ls_old:.4g}: kept")
                g = dict(old)
                m = _pitch_linear_metrics(ls, b_pitch, g, th0, v0)
        fig = D.figure(name, rl, z5, sig_p, f"theta -> elevator, {'PID' if kd_on else 'PI'}"
                       " (servo, airspeed loop closed)", refined=g, build=b_pitch, keys=keys)
        loops[name] = {
            "gains": g, "requirement": "0.087 rad pitch step: settling (2 %) "
            "<= 1.5 s (designed to 1.0 s), overshoot <= 10 % (designed to 5 %)",
            "method": "root locus (zeta 5 % overshoot x sigma 4/1.0 s), then ITAE "
                      "refined (Nelder-Mead from the locus gains)", "achieved_linear": m,
            "root_locus": D.record(rl, z5, sig_p, "PI zero at sigma/2" + (
                ", derivative zero near 4 sigma (kd = kp / (4 sigma))" if kd_on else "") +
                "; setpoint weight b 0.5", fig),
            "flown_nonlinear": {"manoeuvre": "0.087 rad pitch step, 4 s",
                                "root_locus": D.flown(b_pitch, g0, lambda t: pitch_step_refs,
                                                      4.0, m_pitch),
                                "refined": D.flown(b_pitch, g, lambda t: pitch_step_refs, 4.0,
                                                   m_pitch)}}
        if note:
            loops[name]["note"] = note
    pitch = loops["pitch_attitude_pid"]["gains"]

    def pitch_loop():
        lp = PitchAttitude(pitch["kp"], pitch["ki"], pitch["kd"])
        lp.pid.b = pitch["b"]
        return lp

    def step_loop(name, build, shape, keys, zeta, sigma, refs, duration, measure, order,
                  scale, requirement, method, shape_text, title, extra=None):
        rl = D.locus(build, shape, keys, zeta, sigma)
        g0 = rl["gains"]

        def to_x(g):
            return [g[k] for k in order]

        def to_g(z):
            return {**g0, **dict(zip(order, (float(v) for v in z), strict=True))}

        def lin_cost(z):
            log = ls.fly(build(to_g(z)), refs, duration)
            return measure(log)
        z = _opt(lambda z: lin_cost(z)[0], to_x(g0), scale)
        start = None
        base = D.baseline.get(name, {}).get("gains")
        if base and set(base) == set(g0):
            zb = _opt(lambda z: lin_cost(z)[0], to_x(base), scale)
            if lin_cost(zb)[0] < lin_cost(z)[0]:
                z, start = zb, ("refined from j3cub's design (controllers/classical.json), "
                                "which ended cheaper than the refinement from the root-locus "
                                "start")
        g, note = D.keep_better(name, to_g(z), lambda x: lin_cost(x)[0], to_x)
        note = note or start
        fig = D.figure(name, rl, zeta, sigma, title, refined=g, build=build, keys=keys)
        loops[name] = {"gains": g, "requirement": requirement, "method": method,
                       "achieved_linear": lin_cost(to_x(g))[1],
                       "root_locus": D.record(rl, zeta, sigma, shape_text, fig),
                       "flown_nonlinear": {
                           "root_locus": D.flown(build, g0, refs, duration, measure),
                           "refined": D.flown(build, g, refs, duration, measure)},
                       **(extra or {})}
        if note:
            loops[name]["note"] = note
        return g

    # -- airspeed hold with throttle ------------------------------------------------------
    sig_v = 4.0 / 8.0

    def b_speed(g):
        return Autopilot([pitch_loop(), AirspeedHold(g["kp"], g["ki"], trim_airspeed=v0)])

    def m_speed(log):
        return requirement_cost(log.time_s, log.signal("airspeed_mps"), v0 + 1.0, v0,
                                5.0, 8.0, 40.0)
    speed = step_loop("airspeed_hold", b_speed, {"kp": 1.0, "ki": sig_v / 2}, ("kp", "ki"),
                      z5, sig_v, lambda t: {"theta": th0, "airspeed": v0 + 1.0}, 20.0,
                      m_speed, ("kp", "ki"), [0.05, 0.02],
                      "1 m/s airspeed step at constant pitch: settling <= 8 s, "
                      "overshoot <= 5 %", "PI on the root locus (engine lag 0.3 s), ITAE "
                      "refined from the locus gains", "PI zero at sigma/2",
                      "airspeed -> throttle, PI (pitch PID closed, engine lag)")

    # -- altitude hold with elevator over the pitch loop ----------------------------------
    sig_h = 4.0 / 15.0

    def b_alt(g):
        return Autopilot([AltitudeHold(g["kp"], g["ki"], g["k_hdot"], theta_trim=th0,
                                       limit=THETA_LIMIT), pitch_loop(),
                          AirspeedHold(speed["kp"], speed["ki"], trim_airspeed=v0)])

    def m_alt(log):
        return requirement_cost(log.time_s, log.signal("altitude_m"), h0 + 20.0, h0,
                                3.0, 15.0, 80.0)
    alt = step_loop("altitude_hold", b_alt,
                    {"kp": 1.0, "ki": sig_h / 2, "k_hdot": 1.0 / (4 * sig_h),
                     "theta_limit": THETA_LIMIT}, ("kp", "ki", "k_hdot"), z3, sig_h,
                    lambda t: {"altitude": h0 + 20.0, "airspeed": v0}, 40.0, m_alt,
                    ("kp", "ki", "k_hdot"), [0.01, 0.002, 0.05],
                    "20 m altitude step: settling <= 15 s, overshoot <= 3 %, pitch command "
                    "within +/-20 deg", "PI on altitude + climb-rate damping on the root "
                    "locus, ITAE refined from the locus gains",
                    "PI zero at sigma/2, climb-rate zero at 4 sigma (k_hdot = kp/(4 sigma))",
                    "altitude -> theta ref (pitch PID, airspeed PI closed)")

    # -- flight-path angle hold over the pitch loop (feedforward + PI) --------------------
    g_step = math.radians(3.0)
    sig_g = 4.0 / 4.0

    def b_fpa(g):
        return Autopilot([FlightPathHold(g["kp"], g["ki"], theta_trim=th0), pitch_loop(),
                          AirspeedHold(speed["kp"], speed["ki"], trim_airspeed=v0)])

    def m_fpa(log):
        gam = log.signal("theta") - log.signal("alpha_rad")
        return requirement_cost(log.time_s, gam, g_step, 0.0, 5.0, 4.0, 30.0)
    step_loop("flight_path_hold", b_fpa, {"kp": 1.0, "ki": sig_g / 2}, ("kp", "ki"), z5,
              sig_g, lambda t: {"gamma": g_step, "airspeed": v0}, 15.0, m_fpa, ("kp", "ki"),
              [0.1, 0.1], "3 deg flight-path step: settling <= 4 s, overshoot <= 5 %",
              "theta_ref = theta_trim + gamma_ref + PI(gamma error), PI on the root locus, "
              "ITAE refined from the locus gains", "PI zero at sigma/2",
              "gamma -> theta ref (pitch PID, airspeed PI closed)")

    # -- altitude hold with throttle, airspeed with elevator (thesis's alternative) -------
    sig_ht = 4.0 / 30.0

    def b_alt_thr(g):
        return Autopilot([AirspeedPitchHold(g["kv_theta"], g["kiv_theta"], theta_trim=th0,
                                            trim_airspeed=v0),
                          pitch_loop(), AltitudeHoldThrottle(g["kp"], g["ki"])])

    def m_alt_thr(log):
        dv = float(np.max(np.abs(log.signal("airspeed_mps") - v0)))
        cost, m = requirement_cost(log.time_s, log.signal("altitude_m"), h0 + 20.0, h0,
                                   5.0, 30.0, 120.0, extra=((dv - 1.0) / 1.0,))
        return cost, {**m, "max_airspeed_dev_mps": dv}
    inner = D.locus(b_alt_thr, {"kp": 0.0, "ki": 0.0, "kv_theta": -1.0,
                                "kiv_theta": -sig_v / 2}, ("kv_theta", "kiv_theta"), z5, sig_v)
    D.figure("altitude_hold_throttle_inner", inner, z5, sig_v,
             "inner: airspeed -> theta ref (pitch PID closed)")
    gi = inner["gains"]
    step_loop("altitude_hold_throttle", b_alt_thr,
              {"kp": 1.0, "ki": sig_ht / 2, "kv_theta": gi["kv_theta"],
               "kiv_theta": gi["kiv_theta"]}, ("kp", "ki"), z5, sig_ht,
              lambda t: {"altitude": h0 + 20.0, "airspeed": v0}, 60.0, m_alt_thr,
              ("kp", "ki", "kv_theta", "kiv_theta"), [0.01, 0.002, 0.05, 0.01],
              "20 m altitude step by throttle (authority -0.15..+0.35) with the airspeed "
              "held by the elevator: settling <= 30 s, overshoot <= 5 %, airspeed within "
              "1 m/s", "PI altitude -> throttle, PI airspeed -> theta reference, each on "
              "its root locus (inner first), ITAE refined from the locus gains",
              "inner airspeed PI zero at sigma_v/2 (sigma_v 4/8 s, its K on the inner locus"
              " rlocus_altitude_hold_throttle_inner.png); outer PI zero at sigma/2",
              "altitude -> throttle (airspeed-by-pitch, pitch PID closed)",
              extra={"root_locus_inner": {"k": inner["k"], "poles": _pairs(inner["poles"]),
                                          "zeta_line": z5, "sigma_line": sig_v}})

    # -- Dutch-roll (yaw) dampers: r -> rudder, root locus ---------------------------------
    def b_yaw(cutoff):
        return lambda g: Autopilot([YawDamper(g["k"], cutoff)])
    Gr = siso(lin.lateral, "r", "rudder")

    def dutch(k, cutoff):
        W = ct.tf([1.0, 0.0], [1.0, cutoff]) if cutoff > 0 else 1.0
        cl = ct.feedback(Gr * SERVO, k * W, sign=1)
        return [d for d in damp_table(cl) if 2 < d["wn_radps"] < 15 and d["pole_im"] > 0]

    def m_yaw(log):
        r = log.signal("r")
        t = log.time_s
        late = t > t[-1] - 2.0
        return 0.0, {"max_abs_r_radps": float(np.max(np.abs(r))),
                     "late_abs_r_radps": float(np.max(np.abs(r[late])))}

    def yaw_flight(cutoff, k):
        start_at(sim, tr.state, tr.inputs)
        return m_yaw(_fly_pulse(sim, Autopilot([YawDamper(k, cutoff)]), 8.0))[1]
    for name, cutoff, zeta, title, req in (
            ("yaw_damper_static", 0.0, 0.35, "static r -> rudder (servo)",
             "Dutch-roll damping > 0.35 (thesis yaw damper target)"),
            ("yaw_damper", 1.0, 0.55, "washout r -> rudder, s/(s+1) (servo)",
             "Dutch-roll damping >= 0.5 on the linear model")):
        rl = D.locus(b_yaw(cutoff), {"k": 1.0, "cutoff": cutoff}, ("k",), zeta, None,
                     wn_min=2.0)
        fig = D.figure("dutch_roll_damper" if cutoff else name, rl, zeta, None, title,
                       radius=12.0)
        fl = yaw_flight(cutoff, rl["k"])
        loops[name] = {"gains": {"k": rl["k"], "cutoff": cutoff}, "requirement": req,
                       "method": f"root locus, gain_for_damping(zeta={zeta})" + (
                           " with washout s/(s+1)" if cutoff else ", static gain"),
                       "achieved_linear": {"dutch_roll": dutch(rl["k"], cutoff)},
                       "root_locus": D.record(rl, zeta, None, "K s/(s+1)" if cutoff else
                                              "K (static)", fig),
                       "flown_nonlinear": {"manoeuvre": "0.087 rad rudder pulse 0.5-1.0 s, "
                                           "damper on, 8 s", "root_locus": fl, "refined": fl}}
    loops["yaw_damper_static"]["note"] = ("a static gain also opposes steady turns; the "
                                          "washout version (yaw_damper) is flown")
    yd = loops["yaw_damper"]["gains"]

    # -- roll attitude: phi -> p command -> aileron, yaw damper inside ---------------------
    sig_r = 4.0 / 1.5

    def b_roll(g):
        return Autopilot([RollAttitude(g["k_phi"], g["ki_phi"], g["k_p"]),
                          YawDamper(yd["k"], yd["cutoff"])])

    def m_roll(log):
        return requirement_cost(log.time_s, log.signal("phi"), math.radians(20), 0.0,
                                5.0, 1.5, 12.0)
    z_in = 0.7
    rinner = D.locus(b_roll, {"k_phi": 0.0, "ki_phi": 0.0, "k_p": -1.0}, ("k_p",), z_in,
                     3 * sig_r)
    D.figure("roll_attitude_inner", rinner, z_in, 3 * sig_r,
             "inner: roll rate -> aileron (yaw damper closed)")
    ro = step_loop("roll_attitude", b_roll,
                   {"k_phi": 1.0, "ki_phi": sig_r / 2, "k_p": rinner["gains"]["k_p"]},
                   ("k_phi", "ki_phi"), z5, sig_r, lambda t: {"phi": math.radians(20)}, 6.0,
                   m_roll, ("k_phi", "ki_phi", "k_p"), [1.0, 0.5, 0.1],
                   "20 deg bank step: settling <= 1.5 s, overshoot <= 5 %",
                   "inner roll-rate gain then outer PI, each on its root locus, ITAE "
                   "refined from the locus gains", "inner k_p: roll-rate loop at the zeta 0.7 x "
                   "3 sigma point (rlocus_roll_attitude_inner.png); outer PI zero at sigma/2",
                   "phi -> p command (roll-rate loop, yaw damper closed)",
                   extra={"root_locus_inner": {"k": rinner["k"],
                                               "poles": _pairs(rinner["poles"]),
                                               "zeta_line": z_in,
                                               "sigma_line": 3 * sig_r}})

    # -- heading hold with coordinated turns -----------------------------------------------
    target = math.radians(90)
    sig_psi = 4.0 / 12.0

    def b_head(g):
        return Autopilot([HeadingHold(g["kp"], g["ki"]),
                          RollAttitude(ro["k_phi"], ro["ki_phi"], ro["k_p"],
                                       p_limit=TURN_ROLL_RATE),
                          SideslipHold(g["k_beta"], g["ki_beta"]),
                          YawDamper(yd["k"], yd["cutoff"]),
                          AltitudeHold(alt["kp"], alt["ki"], alt["k_hdot"], theta_trim=th0,
                                       limit=THETA_LIMIT),
                          pitch_loop(), AirspeedHold(speed["kp"], speed["ki"],
                                                     trim_airspeed=v0)])

    def m_head(log):
        beta = float(np.max(np.abs(log.signal("beta_rad"))))
        cost, m = requirement_cost(log.time_s, log.signal("psi"), target, 0.0, 3.0, 12.0,
                                   50.0, extra=((beta - math.radians(1.5)) /
                                                math.radians(1.5),))
        return cost, {**m, "max_abs_beta_rad": beta}
    sig_b = 4 * sig_psi
    binner = D.locus(b_head, {"kp": 0.0, "ki": 0.0, "k_beta": 1.0, "ki_beta": sig_b / 2,
                              "bank_limit": math.radians(30),
                              "roll_rate_limit": TURN_ROLL_RATE}, ("k_beta", "ki_beta"), z5,
                     sig_b)
    D.figure("heading_hold_sideslip", binner, z5, sig_b,
             "inner: sideslip -> rudder, PI (roll, yaw damper closed)")
    gb = binner["gains"]
    step_loop("heading_hold", b_head,
              {"kp": 1.0, "ki": sig_psi / 2, "k_beta": gb["k_beta"], "ki_beta": gb["ki_beta"],
               "bank_limit": math.radians(30), "roll_rate_limit": TURN_ROLL_RATE},
              ("kp", "ki"), z3, sig_psi,
              lambda t: {"heading": target, "altitude": h0, "airspeed": v0}, 25.0, m_head,
              ("kp", "ki", "k_beta", "ki_beta"), [0.5, 0.05, 0.5, 0.5],
              "90 deg heading change: overshoot <= 3 % (< 5 deg), |beta| <= 1.5 deg, "
              "settling <= 12 s", "PI sideslip -> rudder then PI heading -> bank, each on "
              "its root locus, ITAE refined from the locus gains",
              "sideslip PI zero at sigma_b/2 with sigma_b = 4 sigma "
              "(rlocus_heading_hold_sideslip.png); heading PI zero at sigma/2",
              "heading -> bank (roll, sideslip, yaw damper closed)",
              extra={"root_locus_inner": {"k": binner["k"], "poles": _pairs(binner["poles"]),
                                          "zeta_line": z5, "sigma_line": sig_b}})

    doc = {"provenance": provenance(extra={
               "made_by": "scripts/design_classical.py",
               "trim": {"airspeed_mps": v0, "altitude_m": h0},
               "servo": "10/(s+10)", "engine_tau_s": ENGINE_TAU_S}
               | ({"aircraft": aircraft} if aircraft != "j3cub" else {})),     # absent: j3cub
           "trim": {"theta_rad": th0, "airspeed_mps": v0, "altitude_m": h0},
           "loops": loops}
    write_json(out, _jsonable(doc))
    return doc


def _fly_pulse(sim, ap, duration):
    """A rudder pulse (5 deg, 0.5-1.0 s) on top of the damper's command."""

    class _Pulse:
        loops = ap.loops
        t = 0.0
        last_refs: dict = {}

        def reset(self):
            ap.reset()
            self.t = 0.0

        def update(self, m, refs, dt):
            u = ap.update(m, refs, dt)
            self.last_refs = ap.last_refs
            u[3] += math.radians(5.0) if 0.5 <= self.t < 1.0 else 0.0
            self.t += dt
            return u
    return fly(sim, duration, autopilot=_Pulse(), references=lambda t: {})


def _pitch_linear_cost(ls, build, g, th0, v0) -> float:
    log = ls.fly(build(g), lambda t: {"theta": th0 + PITCH_STEP, "airspeed": v0}, 4.0)
    return requirement_cost(log.time_s, log.signal("theta"), th0 + PITCH_STEP, th0, 5.0,
                            1.0, 10.0)[0]


def _pitch_linear_metrics(ls, build, g, th0, v0) -> dict:
    log = ls.fly(build(g), lambda t: {"theta": th0 + PITCH_STEP, "airspeed": v0}, 4.0)
    return requirement_cost(log.time_s, log.signal("theta"), th0 + PITCH_STEP, th0, 5.0,
                            1.0, 10.0)[1]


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
    ap.add_argument("--aircraft", default="j3cub",
                    help="aircraft designed on (default j3cub); another writes "
                         "controllers/classical_NAME.json with --install")
    a = ap.parse_args()
    from jsbcub.resources import check_aircraft
    aircraft = check_aircraft(a.aircraft)
    out = artifact_path(a, artifact_for(aircraft))
    doc = design(out, Path(a.plots), aircraft)
    for name, lp in doc["loops"].items():
        print(f"{name:<20} " + ", ".join(f"{k} {v:.4g}" for k, v in lp["gains"].items()))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
