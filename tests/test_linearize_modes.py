"""Linearization by finite differences and the five modes against thesis chapter 4."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbcub.linearize import step_sensitivity


def test_linear_models_are_named_and_finite(reference):
    _, _, lin, _ = reference
    assert list(lin.full.state_labels) == ["x_N", "y_E", "z_D", "u", "v", "w", "phi",
                                           "theta", "psi", "p", "q", "r"]
    assert list(lin.full.input_labels) == ["throttle", "elevator", "aileron", "rudder"]
    assert list(lin.longitudinal.state_labels) == ["u", "w", "q", "theta"]
    assert list(lin.longitudinal.input_labels) == ["elevator", "throttle"]
    assert list(lin.lateral.state_labels) == ["v", "p", "r", "phi"]
    assert list(lin.lateral.input_labels) == ["aileron", "rudder"]
    assert list(lin.longitudinal_h.state_labels)[-1] == "h"
    assert list(lin.lateral_psi.state_labels)[-1] == "psi"
    for s in (lin.full, lin.longitudinal, lin.lateral, lin.longitudinal_h, lin.lateral_psi):
        assert np.all(np.isfinite(s.A)) and np.all(np.isfinite(s.B))


def test_kinematic_rows_of_the_full_model_are_exact(reference):
    _, tr, lin, _ = reference
    A = np.asarray(lin.full.A)
    # theta-dot = q cos(phi) - r sin(phi) at wings level: d(theta_dot)/dq = 1
    assert A[7, 10] == pytest.approx(1.0, abs=1e-6)
    # h-dot = u sin(theta) - w cos(theta): d(z_D dot)/dtheta = -V (level flight)
    assert A[2, 7] == pytest.approx(-tr.airspeed_mps, rel=1e-4)
    # altitude equation of the augmented model has the opposite sign
    lon_h = np.asarray(lin.longitudinal_h.A)
    assert lon_h[4, 3] == pytest.approx(tr.airspeed_mps, rel=1e-4)


def test_control_signs_follow_the_thesis_convention(reference):
    _, _, lin, _ = reference
    B = np.asarray(lin.full.B)
    assert B[10, 1] < 0      # positive elevator: nose-down pitch acceleration
    assert B[9, 2] < 0       # positive aileron: left-roll acceleration
    assert B[11, 3] < 0      # positive rudder: nose-left yaw acceleration
    assert B[3, 0] > 0       # throttle accelerates


def test_halving_the_finite_difference_steps_changes_A_by_less_than_1_percent(reference):
    sim, tr, _, _ = reference
    s = step_sensitivity(sim, tr)
    assert s["A_full"] < 0.01
    assert s["A_longitudinal"] < 0.01
    assert s["A_lateral"] < 0.01
    assert s["B_full"] < 0.01


def test_short_period_matches_thesis_within_tolerance(reference):
    m = reference[3]["short_period"]
    assert m.wn_radps == pytest.approx(17.59, rel=0.10)
    assert m.zeta == pytest.approx(0.839, abs=0.08)


def test_phugoid_matches_thesis_within_tolerance(reference):
    m = reference[3]["phugoid"]
    assert m.wn_radps == pytest.approx(0.707, rel=0.15)
    assert m.zeta == pytest.approx(0.075, abs=0.03)
    assert m.period_s == pytest.approx(2 * math.pi / m.eigenvalue.imag)


def test_roll_mode_matches_thesis_within_tolerance(reference):
    m = reference[3]["roll"]
    assert m.eigenvalue.imag == pytest.approx(0.0, abs=1e-9)   # modes.py: real below 1e-9
    assert m.time_constant_s == pytest.approx(0.0532, rel=0.15)


def test_spiral_mode_is_stable_and_matches_thesis_within_tolerance(reference):
    m = reference[3]["spiral"]
    assert m.eigenvalue.real < 0
    assert m.time_constant_s == pytest.approx(22.2, rel=0.30)


def test_dutch_roll_matches_thesis_within_tolerance(reference):
    m = reference[3]["dutch_roll"]
    assert m.wn_radps == pytest.approx(5.20, rel=0.10)
    assert m.zeta == pytest.approx(0.300, abs=0.05)


def test_modes_are_identified_by_eigenvector_content(reference):
    ma = reference[3]
    ph = ma["phugoid"].eigenvector
    sp = ma["short_period"].eigenvector
    # phugoid: dominated by u (normalised to 1 at 0 deg, thesis eq. 4.10); short period by
    # w and q; roll by p; spiral by phi
    assert ph["u"] == pytest.approx((1.0, 0.0), abs=1e-9)   # (gain, phase deg)
    assert max(sp, key=lambda k: sp[k][0] / {"u": 15, "w": 5, "q": 1.05, "theta": 0.26}[k]) \
        in ("w", "q")
    # v / v[k] in complex arithmetic gives 1 to a few ulp (0.9999999999999999 on numpy 2.4)
    assert ma["roll"].eigenvector["p"][0] == pytest.approx(1.0, abs=1e-12)
    sl = ma["spiral"].eigenvector
    assert sl["phi"][0] > sl["p"][0]


def test_real_modal_form_is_block_diagonal_and_reproduces_the_eigenvalues(reference):
    ma = reference[3]
    F = ma.F_lon
    off = F.copy()
    off[:2, :2] = 0
    off[2:, 2:] = 0
    assert np.max(np.abs(off)) < 1e-8 * np.max(np.abs(F))
    sp = ma["short_period"].eigenvalue
    assert np.sort(np.linalg.eigvals(F[:2, :2]).imag)[1] == pytest.approx(sp.imag, rel=1e-8)
    assert set(ma.effectiveness) == {
        "elevator_throttle_phugoid", "elevator_throttle_short_period", "aileron_rudder_roll",
        "aileron_rudder_spiral", "rudder_aileron_dutch_roll"}
    assert all(math.isfinite(v) and v > 0 for v in ma.effectiveness.values())
