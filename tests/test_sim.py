"""The JSBSim adapter: one state definition, validated properties, clear errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbcub.sim import SimulationDiverged, Simulator, UnknownPropertyError
from jsbcub.state import INPUT_NAMES, STATE_NAMES


def test_state_vector_round_trips_through_jsbsim(fresh_sim):
    x = np.array([12.0, -7.0, -180.0, 16.0, 0.5, 1.2, 0.1, 0.05, 0.3, 0.02, -0.01, 0.03])
    fresh_sim.set_state(x, [0.3, 0.01, 0.0, 0.0])
    assert fresh_sim.state() == pytest.approx(x, abs=1e-6)
    assert len(STATE_NAMES) == 12 and len(INPUT_NAMES) == 4


def test_derivatives_match_one_integration_step(fresh_sim):
    s = fresh_sim
    x = np.array([0, 0, -150.0, 15.0, 0.3, 0.6, 0.05, 0.04, 0.2, 0.01, 0.02, -0.01])
    u = [0.3, 0.0, 0.0, 0.0]
    xd = s.evaluate(x, u)
    s.start_flight()
    x1 = s.step(1)
    est = (x1 - x) / s.dt
    # the first step after initialisation is an Euler step of JSBSim's own derivatives
    assert est == pytest.approx(xd, rel=0.02, abs=1e-3)


def test_unknown_property_raises_an_error_naming_it(fresh_sim):
    with pytest.raises(UnknownPropertyError, match="fcs/elevatorr-cmd-rad"):
        fresh_sim["fcs/elevatorr-cmd-rad"] = 0.1
    with pytest.raises(UnknownPropertyError, match="aero/nonsense"):
        _ = fresh_sim["aero/nonsense"]


def test_missing_aircraft_file_gives_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="aircraft file not found"):
        Simulator(aircraft_root=tmp_path)
    with pytest.raises(FileNotFoundError, match="nosuchplane"):
        Simulator(aircraft="nosuchplane")


def test_dt_is_set_before_loading(fresh_sim):
    assert fresh_sim.fdm.get_delta_t() == pytest.approx(1 / 240)
    s = Simulator(dt=1 / 400)
    assert s.fdm.get_delta_t() == pytest.approx(1 / 400)
    with pytest.raises(ValueError, match="dt"):
        Simulator(dt=0.5)


def test_surfaces_follow_the_servo_lag_and_limits(fresh_sim):
    s = fresh_sim
    from jsbcub.trim import trim
    trim(s)
    e0 = s.surfaces()[1]
    s.set_inputs([0, 0.02, 0, 0])
    s.step(int(0.1 / s.dt))        # one time constant of 10/(s+10)
    de = s.surfaces()[1] - e0
    assert de == pytest.approx(0.02 * (1 - math.exp(-1)), rel=0.05)
    s.set_inputs([0, 2.0, 0, 0])   # far beyond travel
    s.step(240)
    assert s.surfaces()[1] == pytest.approx(0.4363, abs=1e-4)


def test_divergence_is_reported_with_time_and_state(fresh_sim):
    s = fresh_sim
    x = np.array([0, 0, -150.0, 15.0, 0, 0, 0, 0, 0, 0, 0, 0])
    s.set_state(x, [0.3, 0, 0, 0])
    s.start_flight()
    s.fdm["ic/u-fps"] = float("nan")
    s.fdm.run_ic()
    with pytest.raises(SimulationDiverged, match=r"t = .* non-finite"):
        s.step(2)


def _properties(sim) -> dict[str, float]:
    out = {}
    for line in sim.fdm.query_property_catalog("").splitlines():
        name = line.split(" ")[0]
        out[name] = sim.fdm.get_property_value(name)
    return out


# not reset (Simulator.reset): the frame counter, the piston engine's oil temperature and
# pressure (they act on nothing), and the gear's side-friction scratch values
_NOT_RESET = ("simulation/frame", "propulsion/engine/oil-", "side_friction_coeff")


def test_a_reset_instance_is_a_new_one_bit_for_bit():
    """After flights with JSBSim's turbulence, a wind, commands, and Monte Carlo-style
    parameter changes, reset() leaves every property as in a new Simulator once both are
    put at the same state, and the next flight is the same bits."""
    from jsbcub.kernel import start_at
    from jsbcub.trim import trim
    ref = Simulator()
    tr = trim(ref, airspeed=15.0, altitude=150.0)
    used = Simulator()
    for k in range(2):
        start_at(used, tr.state, tr.inputs)
        used.set_inputs((0.1, 0.05 * (k + 1), 0.02, -0.01))
        used.step(200)
        used.set_jsbsim_turbulence("milspec", 5.0, 3, seed=4 + k)
        used.set_wind_ned((3.0, 1.0, 0.5))
        used.set_gust_rates((0.01, 0.02, 0.0))
        used.step(100)
        used["fcs/servo-bandwidth-rad_sec"] = 8.0
        used["aero/param/Cmq"] = -10.0
        used.reset()
    new = Simulator()
    for sim in (new, used):
        start_at(sim, tr.state, tr.inputs)
    a, b = _properties(new), _properties(used)
    differ = [k for k in a if not any(s in k for s in _NOT_RESET)
              and float(a[k]).hex() != float(b[k]).hex()]       # the same bits
    assert differ == []
    xs = []
    for sim in (new, used):
        sim.set_inputs((0.0, 0.03, 0.0, 0.0))
        xs.append(np.array([sim.step() for _ in range(300)]))
    assert np.ptp(xs[0][:, 7]) > 1e-3                  # a real response was compared
    assert [v.hex() for v in xs[0].ravel()] == [v.hex() for v in xs[1].ravel()]


def test_advance_is_step_without_the_array(fresh_sim):
    """Simulator.advance (the kernel's per-step call) returns the numbers step() returns,
    as Python floats, and raises at a non-finite state as step does."""
    from jsbcub.kernel import start_at
    from jsbcub.sim import SimulationDiverged, Simulator
    from jsbcub.trim import trim
    tr = trim(fresh_sim)
    pair = [Simulator(), Simulator()]
    for s in pair:
        start_at(s, tr.state, tr.inputs)
        s.set_inputs((0.1, -0.02, 0.01, 0.0))
    for _ in range(50):
        a = pair[0].advance()
        b = pair[1].step()
        assert isinstance(a, list) and all(type(v) is float for v in a)
        assert [v.hex() for v in a] == [float(v).hex() for v in b]
    s = pair[0]
    s.fdm["ic/u-fps"] = math.nan            # as test_divergence_is_reported_...
    s.fdm.run_ic()
    with pytest.raises(SimulationDiverged, match=r"t = .* non-finite"):
        s.advance()
