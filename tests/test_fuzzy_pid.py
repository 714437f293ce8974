"""The fuzzy-PID controller: reduces to its base PID, adjusts gains within its authority."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbcub.controllers import PID
from jsbcub.controllers.fuzzy_pid import FuzzyPID


def test_with_zero_authority_it_is_exactly_the_base_pid():
    f = FuzzyPID(2.0, 1.0, 0.1, k1=5.0, k2=1.0, authority=(0.0, 0.0, 0.0))
    p = PID(2.0, 1.0, 0.1, n=40.0, derivative_on="measurement")
    rng = np.random.default_rng(3)
    for y in rng.normal(size=200):
        assert f.update(1.0, y, 0.01) == pytest.approx(p.update(1.0, y, 0.01), rel=1e-12, abs=1e-12)


def test_gains_move_within_the_authority_and_follow_the_rule_table():
    f = FuzzyPID(2.0, 1.0, 0.1, k1=5.0, k2=1.0)
    seen = []
    for y in np.linspace(-1, 1, 400):
        f.update(0.0, float(y), 0.01)
        seen.append(f.gains)
    g = np.array(seen)
    bound = 1 + 0.5 * 17 / 24 + 1e-9        # FIS output reaches +/-17/24
    assert np.all(g[:, 0] <= 2.0 * bound) and np.all(g[:, 0] >= 2.0 * (2 - bound))
    assert np.ptp(g[:, 0]) > 0.1            # the FIS does adjust Kp
    f.reset()
    f.update(0.0, 0.0, 0.01)                # e = 0, de = 0: the ZE/ZE cell is ZZZ
    assert f.gains == pytest.approx((2.0, 1.0, 0.1))


def test_bad_parameters_are_rejected():
    with pytest.raises(ValueError, match="scaling"):
        FuzzyPID(1.0, 0.0, 0.0, k1=0.0, k2=1.0)
    with pytest.raises(ValueError, match="authority"):
        FuzzyPID(1.0, 0.0, 0.0, k1=1.0, k2=1.0, authority=(2.0, 0.0, 0.0))


def test_fuzzy_pid_controls_a_first_order_plant_to_its_reference():
    f = FuzzyPID(2.0, 4.0, 0.0, k1=2.0, k2=0.5, lo=-10, hi=10)
    y, dt = 0.0, 0.01
    for _ in range(1000):
        u = f.update(1.0, y, dt)
        y += dt * (-y + u)                  # y' = -y + u
    assert y == pytest.approx(1.0, abs=1e-3)
    assert math.isfinite(u)
