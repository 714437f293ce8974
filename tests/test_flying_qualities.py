"""MIL-F-8785C Class I levels (jsbcub.flying_qualities) and `jsbcub flying-qualities`."""

from __future__ import annotations

import json
import math

import control as ct
import numpy as np
import pytest
from scipy.linalg import expm

from jsbcub import flying_qualities as fq
from jsbcub.cli import main

EPS = 1e-6     # a value this far past a boundary is on the other side of it


# -- the level functions at their boundaries ------------------------------------------------

def test_short_period_damping_levels_change_exactly_at_table_iv() -> None:
    f = fq.short_period_damping_level
    assert f(0.30, "B") == 1 and f(0.30 - EPS, "B") == 2
    assert f(0.20, "B") == 2 and f(0.20 - EPS, "B") == 3
    assert f(0.15, "B") == 3 and f(0.15 - EPS, "B") == 4
    assert f(2.00, "B") == 1 and f(2.00 + EPS, "B") == 3      # no Level-3 maximum
    assert f(0.35, "A") == 1 and f(0.35 - EPS, "A") == 2
    assert f(1.30, "A") == 1 and f(1.30 + EPS, "A") == 2
    assert f(0.25 - EPS, "C") == 3


def test_short_period_frequency_levels_follow_the_figures_lines() -> None:
    f = fq.short_period_frequency_level
    na = 10.0
    # Category B: wn^2/(n/alpha) in [0.085, 3.6] (1), [0.038, 10] (2), >= 0.038 (3)
    assert f(math.sqrt(3.6 * na), na, "B") == 1
    assert f(math.sqrt(3.6 * na) + EPS, na, "B") == 2
    assert f(math.sqrt(10.0 * na), na, "B") == 2
    assert f(math.sqrt(10.0 * na) + EPS, na, "B") == 3
    assert f(math.sqrt(0.085 * na), na, "B") == 1
    assert f(math.sqrt(0.085 * na) - EPS, na, "B") == 2
    assert f(math.sqrt(0.038 * na) - EPS, na, "B") == 4
    # Category A: the absolute minimum wn 1.0 rad/s (Level 1) and 0.6 (Level 2)
    assert f(1.0, 2.0, "A") == 1 and f(1.0 - EPS, 2.0, "A") == 2
    assert f(0.6 - EPS, 2.0, "A") == 3          # CAP 0.18 >= 0.16: Level 3 has no wn line
    assert f(0.87, 2.0, "C") == 1 and f(0.87 - EPS, 2.0, "C") == 2
    with pytest.raises(ValueError, match="n/alpha"):
        f(5.0, 0.0, "B")


def test_phugoid_levels() -> None:
    wn = 0.5
    assert fq.phugoid_level(0.04, wn) == 1 and fq.phugoid_level(0.04 - EPS, wn) == 2
    assert fq.phugoid_level(0.0, wn) == 2 and fq.phugoid_level(-EPS, wn) == 3
    z55 = -math.log(2.0) / 55.0 / wn               # T2 exactly 55 s
    assert fq.phugoid_level(z55 * (1 - 1e-6), wn) == 3
    assert fq.phugoid_level(z55 * (1 + 1e-6), wn) == 4


def test_dutch_roll_levels_and_the_phi_beta_note() -> None:
    f = fq.dutch_roll_level
    assert f(0.08, 2.0, "B") == 1 and f(0.08 - EPS, 2.0, "B") == 2
    assert f(0.1, 1.5, "B") == 1 and f(0.1, 1.5 - 1e-4, "B") == 2    # zeta wn 0.15
    assert f(0.5, 0.4, "B") == 1 and f(0.5, 0.4 - EPS, "B") == 4      # wn >= 0.4 everywhere
    assert f(0.19, 2.0, "A") == 1 and f(0.19 - EPS, 2.0, "A") == 2
    assert f(0.3, 1.0, "C") == 1 and f(0.3, 1.0 - EPS, "C") == 2
    assert f(-EPS, 2.0, "B") == 4 and f(0.0, 2.0, "B") == 3
    # wn^2 |phi/beta| = 36 > 20: Level 1 needs zeta wn >= 0.15 + 0.014 * 16 = 0.374
    assert f(0.1, 3.0, "B") == 1
    assert f(0.1, 3.0, "B", phi_beta=4.0) == 2
    assert f(0.375 / 3.0, 3.0, "B", phi_beta=4.0) == 1
    assert f(0.1, 3.0, "B", phi_beta=2.0) == 1       # 18 < 20: no raise


def test_roll_and_spiral_levels() -> None:
    r = fq.roll_level
    assert r(1.4, "B") == 1 and r(1.4 + EPS, "B") == 2
    assert r(3.0 + EPS, "B") == 3 and r(10.0 + EPS, "B") == 4
    assert r(1.0 + EPS, "A") == 2 and r(1.0 + EPS, "C") == 2
    assert r(0.1, "B", stable=False) == 4
    s = fq.spiral_level
    ln2 = math.log(2.0)
    assert s(-0.05, "B") == 1 and s(0.0, "B") == 1
    assert s(ln2 / 20.0, "B") == 1 and s(ln2 / 20.0 * (1 + 1e-6), "B") == 2
    assert s(ln2 / 8.0 * (1 + 1e-6), "B") == 3 and s(ln2 / 4.0 * (1 + 1e-6), "B") == 4
    assert s(ln2 / 15.0, "A") == 1 and s(ln2 / 15.0, "B") == 2
    with pytest.raises(ValueError, match="valid: A, B"):
        fq.check_category("D")


# -- the calibrated model ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def model():
    from jsbcub.linearize import linearize
    from jsbcub.modes import analyse_modes
    from jsbcub.sim import Simulator
    from jsbcub.trim import trim
    sim = Simulator()
    tr = trim(sim, 15.0, 150.0)
    lin = linearize(sim, tr)
    return sim, tr, lin, analyse_modes(lin)


def test_n_alpha_is_the_lift_slope_jsbsim_flies(model) -> None:
    """n/alpha from the linear model's w row against q S CL_alpha / (m g) measured on
    JSBSim: the lift at alpha +/- 0.002 rad at the trim speed (the linear model's Z_w also
    carries the drag, ~1 %, and the thrust's normal component)."""
    sim, tr, lin, _ = model
    x0, u0 = np.asarray(tr.state, float), np.asarray(tr.inputs, float)
    lift = []
    for da in (-0.002, 0.002):
        a = tr.alpha_rad + da
        x = x0.copy()
        x[3], x[5] = tr.airspeed_mps * math.cos(a), tr.airspeed_mps * math.sin(a)
        sim.set_state(x, u0)
        lift.append(sim.forces()["lift_n"])
    measured = (lift[1] - lift[0]) / 0.004 / tr.weight_n
    assert fq.n_alpha(lin, tr) == pytest.approx(measured, rel=0.05)
    assert 5.0 < fq.n_alpha(lin, tr) < 25.0


def test_open_loop_levels_of_the_calibrated_model(model) -> None:
    _, tr, lin, ma = model
    m = {d["name"]: d for d in fq.evaluate_open_loop(lin, tr, ma, "B")}
    sp, dr = m["short_period"], m["dutch_roll"]
    assert sp["wn_radps"] == pytest.approx(17.6, abs=0.2)
    assert sp["zeta"] == pytest.approx(0.83, abs=0.01)
    assert sp["level_damping"] == 1
    # 17.6^2 / (n/alpha) is above the Level-2 line (10): the stiff calibrated pitch
    assert sp["cap"] > 10.0 and sp["level_frequency"] == 3 and sp["level"] == 3
    assert dr["zeta"] == pytest.approx(0.30, abs=0.01)
    assert dr["wn_radps"] == pytest.approx(5.2, abs=0.05) and dr["level"] == 1
    assert m["roll"]["time_constant_s"] == pytest.approx(0.053, abs=0.001)
    assert m["roll"]["level"] == 1
    assert m["spiral"]["time_constant_s"] == pytest.approx(22.0, abs=0.5)
    assert m["spiral"]["stable"] and m["spiral"]["level"] == 1
    assert m["phugoid"]["level"] == 1


def test_the_closed_loop_model_is_the_loop_that_flies(model) -> None:
    """closed_loop() against the same Loop objects flown by jsbcub.linear_sim at a small
    step: the pitch PID (setpoint weight 1, so that the absolute theta reference adds no
    constant input) and the roll loop with its yaw damper, q and p from a rate kick."""
    from jsbcub.linear_sim import LinearSimulation
    from jsbcub.loops import build_autopilot
    _, tr, lin, _ = model
    for loops, k in ((["pitch_attitude_pid"], 10), (["roll_attitude", "yaw_damper"], 9)):
        ap = build_autopilot(loops, "classical", tr)
        for lp in ap.loops:
            if hasattr(lp, "pid"):
                lp.pid.b = 1.0
        cl = fq.closed_loop(lin, tr, ap)
        dx0 = np.zeros(12)
        dx0[9], dx0[10] = 0.02, 0.02
        ls = LinearSimulation(lin, tr, dt=2e-4, engine_tau_s=fq.ENGINE_TAU_S)
        log = ls.fly(ap, lambda t: {"theta": tr.theta_rad}, 0.4, dx0=dx0)
        z0 = np.zeros(len(cl.labels))
        z0[:12] = dx0
        A = cl.A(1.0)
        t = log.time_s[::100]
        flown = log.states[::100, k]
        cont = np.array([(expm(A * tt) @ z0)[k] for tt in t])
        assert np.max(np.abs(flown - cont)) < 0.03 * np.max(np.abs(flown)), loops


def test_pitch_rate_damper_raises_the_short_period_damping(model) -> None:
    """q -> elevator (the design's gain kq): with the surface following the command the
    short-period damping rises and its level is no worse; with the 10 rad/s servo the
    closed loop is python-control's feedback(Gq servo, kq) of scripts/design_classical.py."""
    from jsbcub.design import damp_table, siso
    from jsbcub.loops import build_autopilot, load_gains
    _, tr, lin, ma = model
    ap = build_autopilot(["pitch_rate_damper"], "classical", tr)
    open_sp = next(d for d in fq.evaluate_open_loop(lin, tr, ma) if d["name"] ==
                   "short_period")
    direct = fq.evaluate_design(lin, tr, ma, ap, "B", "longitudinal", servo_bandwidth=None)
    sp = direct["modes"][0]
    assert sp["name"] == "short_period"
    assert sp["zeta"] > open_sp["zeta"] + 0.01
    assert sp["level"] <= open_sp["level"]
    assert sp["level_damping"] <= open_sp["level_damping"]
    with_servo = fq.evaluate_design(lin, tr, ma, ap, "B", "longitudinal")["modes"][0]
    kq = load_gains("classical")["pitch_rate_damper"]["kq"]
    gq = siso(lin.longitudinal, "q", "elevator")
    ref = [d for d in damp_table(ct.feedback(gq * ct.tf([10.0], [1.0, 10.0]), kq, sign=1))
           if d["wn_radps"] > 3 and d["pole_im"] > 0][0]
    assert with_servo["zeta"] == pytest.approx(ref["zeta"], abs=1e-3)
    assert with_servo["wn_radps"] == pytest.approx(ref["wn_radps"], rel=1e-3)


def test_yaw_damper_raises_the_dutch_roll_damping(model) -> None:
    from jsbcub.loops import build_autopilot
    _, tr, lin, ma = model
    ap = build_autopilot(["yaw_damper"], "classical", tr)
    d = fq.evaluate_design(lin, tr, ma, ap, "B", "lateral")
    dr = {m["name"]: m for m in d["modes"]}["dutch_roll"]
    assert dr["zeta"] > ma["dutch_roll"].zeta + 0.1 and dr["level"] == 1
    assert {m["name"] for m in d["modes"]} == {"roll", "spiral", "dutch_roll"}


# -- the command ------------------------------------------------------------------------------

def test_cli_json_schema_and_out(capsys: pytest.CaptureFixture[str], tmp_path) -> None:
    out = tmp_path / "fq"
    assert main(["flying-qualities", "--json", "--out", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert [p.name for p in out.iterdir()] == ["flying_qualities.json"]
    assert json.loads((out / "flying_qualities.json").read_text())["modes"] == doc["modes"]
    assert doc["aircraft"] == "j3cub" and doc["category"] == "B"
    assert doc["n_alpha_g_per_rad"] > 0 and "provenance" in doc
    assert [m["name"] for m in doc["modes"]] == ["short_period", "phugoid", "roll", "spiral",
                                                 "dutch_roll"]
    from jsbcub.cli.quality import DESIGNS
    assert [d["loop"] for d in doc["designs"]] == list(DESIGNS)
    for d in doc["designs"]:
        assert d["modes"] and d["level"] == max(m["level"] for m in d["modes"])
        for m in d["modes"]:
            assert m["level"] in (1, 2, 3, 4)
            assert isinstance(m["wn_radps"], float) and isinstance(m["zeta"], float)


def test_cli_table_and_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["flying-qualities", "--category", "a"]) == 0
    out = capsys.readouterr().out
    assert "Category A" in out and "heading_hold" in out and "dutch_roll" in out
    with pytest.raises(SystemExit) as e:
        main(["flying-qualities", "--category", "D"])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert "--category" in err and "valid: A" in err and err.count("\n") == 1
    assert main(["flying-qualities", "--aircraft", "no_such_cub"]) == 2
    err = capsys.readouterr().err
    assert "no_such_cub" in err and err.count("\n") == 1


def test_twin_is_judged_with_its_own_design(capsys: pytest.CaptureFixture[str]) -> None:
    """On the geometry twin the designs judged are by default the ones made for it
    (classical_j3cub_geometry), and the twin's slower short period puts its pitch PID design
    at a better level than j3cub's design flown on the twin (CAP against the twin's own
    n/alpha)."""
    docs = {}
    for gains in (None, "classical"):
        capsys.readouterr()
        argv = ["flying-qualities", "--aircraft", "j3cub_geometry", "--json"]
        assert main(argv + (["--gains", gains] if gains else [])) == 0
        docs[gains] = json.loads(capsys.readouterr().out)
    assert docs[None]["gains"] == "controllers/classical_j3cub_geometry.json"
    assert docs["classical"]["gains"] == "controllers/classical.json"
    lvl = {g: next(d["level"] for d in doc["designs"] if d["loop"] == "pitch_attitude_pid")
           for g, doc in docs.items()}
    assert lvl[None] < lvl["classical"]
