"""Gain scheduling: table interpolation, the designed schedule, and flown against fixed."""

from __future__ import annotations

import json

import numpy as np
import pytest

from jsbcub.resources import scenarios_dir
from jsbcub.scenario import CONTROLLERS_DIR, load_gains
from jsbcub.schedule import GainTable


def plane_table() -> GainTable:
    v = np.array([12.0, 15.0, 20.0])
    h = np.array([0.0, 500.0, 1000.0])
    V, H = np.meshgrid(v, h, indexing="ij")
    f = 2.0 * V - 0.01 * H + 1.0          # bilinear interpolation is exact on a plane
    return GainTable(v, h, {"kp": f, "ki": 2 * f, "kd": 0 * f, "b": 0 * f + 0.5})


def test_bilinear_interpolation_is_exact_on_a_plane_and_clamps_outside():
    t = plane_table()
    assert t(13.7, 321.0)["kp"] == pytest.approx(2 * 13.7 - 3.21 + 1)
    assert t(13.7, 321.0)["ki"] == pytest.approx(2 * (2 * 13.7 - 3.21 + 1))
    assert t(5.0, -50.0)["kp"] == pytest.approx(t(12.0, 0.0)["kp"])       # clamped
    assert t(40.0, 5000.0)["kp"] == pytest.approx(t(20.0, 1000.0)["kp"])


def test_gain_table_rejects_bad_grids():
    with pytest.raises(ValueError, match="increasing"):
        GainTable([15.0, 12.0], [0.0, 1.0], {"kp": np.zeros((2, 2))})
    with pytest.raises(ValueError, match="shape"):
        GainTable([12.0, 15.0], [0.0, 1.0], {"kp": np.zeros((3, 2))})


def test_gain_table_refuses_an_incomplete_design():
    pts = [{"airspeed_mps": 12.0, "altitude_m": 0.0, "ok": False, "reason": "stall"}]
    with pytest.raises(ValueError, match="stall"):
        GainTable.from_points(pts)


SCENARIOS = scenarios_dir()


def _points() -> list[dict]:
    return json.loads((CONTROLLERS_DIR / "pitch_schedule.json").read_text())["points"]


def test_airspeed_schedule_lowers_the_loop_gain_as_the_throttle_gets_stronger():
    """The throttle-to-airspeed gain of the plant grows with speed: the designed PI gain
    factor must fall across the envelope (a schedule that did not vary would not)."""
    t = GainTable.from_points(_points(), "airspeed_gains")
    ref = load_gains("classical")["airspeed_hold"]
    k_slow = t(12.0, 150.0)["kp"] / ref["kp"]
    k_fast = t(25.0, 150.0)["kp"] / ref["kp"]
    assert k_slow > 1.0 > k_fast
    assert k_slow / k_fast > 2.0
    # one factor per point: the PI zero (ki/kp) stays the reference's
    assert t(22.4, 750.0)["ki"] / t(22.4, 750.0)["kp"] == pytest.approx(ref["ki"] / ref["kp"])


def test_scheduled_airspeed_pi_keeps_the_reference_step_where_fixed_gains_overshoot():
    from jsbcub.linearize import linearize
    from jsbcub.metrics import step_metrics
    from jsbcub.schedule import airspeed_step_response
    from jsbcub.sim import Simulator
    from jsbcub.trim import trim
    g = load_gains("classical")
    sim = Simulator()
    tr = trim(sim, 22.4, 750.0)
    lin = linearize(sim, tr)
    pitch = GainTable.from_points(_points())(22.4, 750.0)
    sched = GainTable.from_points(_points(), "airspeed_gains")(22.4, 750.0)
    fixed = {k: g["airspeed_hold"][k] for k in ("kp", "ki")}
    os = {}
    for name, gv in (("sched", sched), ("fixed", fixed)):
        t, y = airspeed_step_response(lin, tr, pitch, g["altitude_hold"], gv)
        os[name] = step_metrics(t, y, 1.0, 0.0)["overshoot_pct"]
    assert os["sched"] < 12.0 < os["fixed"]


def test_gain_scheduling_beats_fixed_gains_on_the_envelope_crossing():
    """Metric: the airspeed-step requirement cost summed over the three steps of the
    crossing (ITAE with overshoot/settling penalties, 30 s window per step)."""
    from jsbcub.scenario import load_scenario, run_scenario
    res = {n: run_scenario(load_scenario(SCENARIOS / f"{n}.toml"))
           for n in ("schedule_envelope", "schedule_envelope_fixed")}
    for r in res.values():
        assert not r["diverged"]
    sched = res["schedule_envelope"]["airspeed_step_cost"]
    fixed = res["schedule_envelope_fixed"]["airspeed_step_cost"]
    assert sched["total"] < 0.7 * fixed["total"]
    # every step of the crossing, not just the sum
    for s, f in zip(sched["steps"], fixed["steps"], strict=True):
        assert s["overshoot_pct"] < f["overshoot_pct"]
