"""Controller blocks, metrics and design tools against analytic results."""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

from jsbcub.controllers import PID, lead_lag, washout
from jsbcub.controllers.lti import first_order_lag
from jsbcub.design import gain_for_damping, margins, rlocfind
from jsbcub.metrics import step_metrics, tracking_metrics


def test_pi_output_is_proportional_plus_integral_of_a_constant_error():
    c = PID(2.0, 3.0)
    dt = 0.01
    for _ in range(100):
        u = c.update(1.0, 0.0, dt)
    # after 1 s of e = 1: kp e + ki * (99 steps of forward-Euler integral)
    assert u == pytest.approx(2.0 + 3.0 * 0.99, rel=1e-12)


def test_filtered_derivative_of_a_ramp_settles_to_kd_times_slope():
    c = PID(0.0, 0.0, kd=0.5, n=20.0)
    dt = 0.001
    for k in range(2000):
        u = c.update(0.3 * k * dt, 0.0, dt)
    assert u == pytest.approx(0.5 * 0.3, rel=1e-3)


def test_back_calculation_anti_windup_recovers_faster_than_a_plain_integrator():
    def run(windup: str) -> int:
        c = PID(1.0, 5.0, lo=-1.0, hi=1.0, windup=windup)
        dt = 0.01
        for _ in range(500):                 # 5 s saturated by a large error
            c.update(10.0, 0.0, dt)
        for k in range(2000):                # error reverses: how long until u < 0?
            if c.update(-1.0, 0.0, dt) < 0:
                return k
        return 10**6
    assert run("back-calculation") < 0.2 * run("none")
    assert run("clamp") < 0.2 * run("none")


def test_setpoint_weight_changes_the_reference_path_not_the_feedback():
    a, b = PID(2.0, 1.0, b=1.0), PID(2.0, 1.0, b=0.0)
    assert a.update(1.0, 0.0, 0.01) - b.update(1.0, 0.0, 0.01) == pytest.approx(2.0)
    a.reset()
    b.reset()
    assert a.update(0.0, 0.5, 0.01) == pytest.approx(b.update(0.0, 0.5, 0.01))


def test_pid_rejects_bad_parameters():
    with pytest.raises(ValueError, match="lo"):
        PID(1.0, lo=1.0, hi=-1.0)
    with pytest.raises(ValueError, match="derivative_on"):
        PID(1.0, derivative_on="sideways")


def test_tustin_filters_match_their_continuous_responses():
    dt = 0.001
    lag = first_order_lag(2.0, 0.5)
    y = [lag.filter(1.0, dt) for _ in range(1000)]
    assert y[-1] == pytest.approx(2.0 * (1 - math.exp(-1.0 / 0.5)), rel=2e-3)
    wo = washout(1.5, 2.0)
    assert wo.filter(1.0, dt) == pytest.approx(1.5, rel=2e-3)    # high-frequency gain k
    y = [wo.filter(1.0, dt) for _ in range(10000)]
    assert abs(y[-1]) < 1e-6                                      # zero DC gain
    assert lead_lag(3.0, 1.0, 4.0).dc_gain() == pytest.approx(0.75)


def test_step_metrics_of_an_analytic_second_order_response():
    z, wn = 0.4, 3.0
    t = np.linspace(0, 10, 100001)
    wd = wn * math.sqrt(1 - z * z)
    y = 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    m = step_metrics(t, y, 1.0, y0=0.0)
    assert m["overshoot_pct"] == pytest.approx(100 * math.exp(-math.pi * z /
                                                              math.sqrt(1 - z * z)), rel=1e-4)
    assert m["peak_time_s"] == pytest.approx(math.pi / wd, rel=1e-3)
    # 2 % settling lies within the classic envelope bound -ln(0.02 sqrt(1-z^2))/(z wn)
    assert m["settling_time_s"] <= -math.log(0.02 * math.sqrt(1 - z * z)) / (z * wn)


def test_first_order_rise_time_is_tau_ln9_and_itae_is_tau_squared():
    tau = 0.7
    t = np.linspace(0, 20, 200001)
    y = 1 - np.exp(-t / tau)
    m = step_metrics(t, y, 1.0, y0=0.0)
    assert m["rise_time_s"] == pytest.approx(tau * math.log(9), rel=1e-4)
    assert m["overshoot_pct"] == pytest.approx(0.0, abs=1e-9)
    assert tracking_metrics(t, np.ones_like(t), y)["itae"] == pytest.approx(tau**2, rel=1e-4)


def test_step_metrics_for_a_negative_step():
    t = np.linspace(0, 10, 10001)
    y = 5 - 2 * (1 - np.exp(-t))
    m = step_metrics(t, y, 3.0)
    assert m["rise_time_s"] == pytest.approx(math.log(9), rel=1e-3)
    assert m["settling_min"] >= 3.0 and m["settling_max"] <= 5.0 * 0.9 + 3.0 * 0.1 + 1e-6


def test_rlocfind_and_gain_for_damping_on_a_textbook_loop():
    L = ct.tf([1.0], [1.0, 2.0, 0.0])           # 1 / (s (s + 2))
    k, poles = rlocfind(L, complex(-1, 1))
    assert k == pytest.approx(2.0)
    assert np.sort_complex(poles) == pytest.approx(np.array([-1 - 1j, -1 + 1j]))
    assert gain_for_damping(L, 1 / math.sqrt(2)) == pytest.approx(2.0, rel=1e-6)
    with pytest.raises(ValueError, match="damping"):
        gain_for_damping(L, 1.5)


def test_margins_of_a_pure_integrator_loop():
    m = margins(ct.tf([2.0], [1.0, 0.0]))
    assert m["phase_margin_deg"] == pytest.approx(90.0)
    assert m["w_gain_crossover"] == pytest.approx(2.0)
