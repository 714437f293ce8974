"""The GA pitch objective flown inside JSBSim (jsbcub.native) against the Python loops,
which stay the reference (issue 13). Stated tolerance: 1e-12 rad on every logged theta and
1e-12 relative on the cost; the channel repeats the Python arithmetic operation for
operation, so in practice the two are the same bits."""
from __future__ import annotations

import math

import numpy as np
import pytest

from jsbcub.axes import AXES, AxisLoop, ControllerSpec, _flight, axis_autopilot
from jsbcub.native import (
    SYSTEM_FILE,
    available,
    pitch_inside,
    render_autopilot_system,
    supports,
)
from jsbcub.resources import aircraft_dir
from jsbcub.tuning import AxisCost

TOL = 1e-12


@pytest.mark.parametrize("aircraft", ["j3cub", "j3cub_geometry"])
def test_committed_system_is_the_rendering(aircraft):
    path = aircraft_dir() / aircraft / "Systems" / f"{SYSTEM_FILE}.xml"
    assert path.read_text() == render_autopilot_system()
    xml = (aircraft_dir() / aircraft / f"{aircraft}.xml").read_text()
    # before the flight controls: its commands are read by them in the same frame
    assert xml.index(f'<system file="{SYSTEM_FILE}"/>') < xml.index('<system file="j3cub_fcs"/>')


def _pair(fl, spec, seed=None):
    ax = AXES["pitch"]
    a = fl.fly(ax, spec, "step", turbulence_seed=seed)
    b = fl.fly(ax, spec, "step", turbulence_seed=seed, native=False)
    return a, b


@pytest.mark.parametrize(("aircraft", "kind"), [("j3cub", "pid"), ("j3cub_geometry", "pid"),
                                               ("j3cub", "fuzzy-pid")])
def test_native_pitch_step_is_the_python_loop(aircraft, kind):
    """The PID inside JSBSim, the fuzzy PID in Python over the native support loops."""
    fl = _flight(15.0, 150.0, "classical", aircraft)
    rng = np.random.default_rng(7)
    moved = 0
    for i in range(6):
        kp, ki, kd = rng.uniform([0.5, 0.0, 0.0], [40.0, 8.0, 6.0])
        spec = ControllerSpec("c", kind, -kp, -ki, -kd, b=float(rng.uniform(0.3, 1.0)),
                              k1=1 / 0.087 if kind == "fuzzy-pid" else None,
                              k2=1.0 if kind == "fuzzy-pid" else None)
        a, b = _pair(fl, spec, seed=None if i % 2 == 0 else 20 + i)
        assert a["diverged"] == b["diverged"]
        for key in ("t", "reference", "signal"):
            assert a[key].shape == b[key].shape
            assert np.max(np.abs(a[key] - b[key])) <= TOL, key
        moved += np.ptp(a["signal"]) > 0.05
    assert moved >= 4                 # real step responses were compared


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
def test_native_cost_and_divergence_match(kind):
    genes = [np.array([20.0, 3.0, 1.5]), np.array([45.0, 1.0, 4.5])]
    nat = AxisCost("pitch", kind, k1=1 / 0.087, k2=1.0)
    py = AxisCost("pitch", kind, k1=1 / 0.087, k2=1.0, native=False)
    for x in genes:
        c1, c2 = nat(x), py(x)
        assert math.isfinite(c1) and c1 > 0
        assert c1 == pytest.approx(c2, rel=TOL, abs=0.0)
    # the wrong sign drives the elevator the wrong way: both call it diverged or both
    # give the same (huge) cost
    fl = _flight(15.0, 150.0, "classical")
    bad = ControllerSpec("bad", "pid", 400.0, 900.0, 0.0)
    a, b = _pair(fl, bad)
    assert a["diverged"] == b["diverged"]
    if not a["diverged"]:
        assert np.max(np.abs(a["signal"] - b["signal"])) <= TOL


def test_what_has_no_native_form_flies_in_python():
    fl = _flight(15.0, 150.0, "classical")
    ax = AXES["pitch"]
    tr = fl.trim
    fz = ControllerSpec("f", "fuzzy-pid", -20.0, -6.0, -1.5, k1=1 / 0.087, k2=1.0)
    pid = ControllerSpec("p", "pid", -20.0, -6.0, -1.5)
    with_pid = axis_autopilot(ax, AxisLoop(ax, pid.build(ax)), tr)
    with_fuzzy = axis_autopilot(ax, AxisLoop(ax, fz.build(ax)), tr)
    assert supports(with_pid) and pitch_inside(with_pid)
    assert supports(with_fuzzy) and not pitch_inside(with_fuzzy)
    roll = AXES["roll"]
    assert not supports(axis_autopilot(roll, AxisLoop(roll, pid.build(roll)), tr))
    assert available(fl.sim)
    # a reference that changes (the doublet), the PID inside JSBSim and the fuzzy PID in
    # Python, calm and turbulent: the same bits as the Python loops
    for spec, seed in ((pid, None), (fz, 9)):
        a = fl.fly(ax, spec, "doublet", turbulence_seed=seed)
        b = fl.fly(ax, spec, "doublet", turbulence_seed=seed, native=False)
        assert not a["diverged"] and np.ptp(a["signal"]) > 0.05
        for key in ("t", "reference", "signal"):
            assert np.max(np.abs(a[key] - b[key])) <= TOL, key


def test_channel_is_off_outside_native_flights():
    """A Python flight after a native one on the same instance: the channel has stopped
    writing the commands (the Python loop's own commands reach the surfaces)."""
    fl = _flight(15.0, 150.0, "classical")
    ax = AXES["pitch"]
    pid = ControllerSpec("p", "pid", -20.0, -6.0, -1.5)
    fl.fly(ax, pid, "step", reuse_instance=True)
    sim = fl._reused
    assert sim["ap/enabled"] == pytest.approx(0.0, abs=0.0)
    assert sim["ap/pitch-internal"] == pytest.approx(0.0, abs=0.0)
    sim.set_inputs((0.0, 0.123, 0.0, 0.0))
    sim.step()
    assert sim["fcs/elevator-cmd-rad"] == pytest.approx(0.123, abs=1e-15)


def test_a_native_flight_stops_at_the_first_non_finite_theta():
    """A NaN gain (written behind the Python objects' back) makes the elevator command and
    then the state non-finite: the flight stops there, theta finite up to it."""
    from jsbcub.kernel import start_at
    from jsbcub.native import NativePitchFlight
    from jsbcub.sim import Simulator
    fl = _flight(15.0, 150.0, "classical")
    ax, tr = AXES["pitch"], fl.trim
    pid = ControllerSpec("p", "pid", -20.0, -6.0, -1.5)
    sim = Simulator()
    start_at(sim, tr.state, tr.inputs)
    flight = NativePitchFlight(sim, axis_autopilot(ax, AxisLoop(ax, pid.build(ax)), tr),
                               {"theta": tr.theta_rad + 0.087, "phi": tr.phi_rad,
                                "airspeed": tr.airspeed_mps})
    sim["ap/pitch-kp"] = math.nan
    y, diverged = flight.fly(960)
    assert diverged and 0 < len(y) < 960
    assert all(math.isfinite(v) for v in y)
    assert sim["ap/enabled"] == pytest.approx(0.0, abs=0.0)      # switched off again


def test_constant_runs_split_where_the_reference_changes():
    """The frames over which a native flight writes ap/pitch-ref once: a new run wherever
    the bits change, a zero's sign included (-0.0 and 0.0 are different writes); no
    values: one run with nothing to write."""
    from jsbcub.native import _constant_runs
    v = [1.0, 1.0, 2.0, 2.0, 2.0, -0.0, 0.0, math.nan, math.nan, 3.0]
    runs = _constant_runs(v, len(v))
    assert [(a, b) for a, b, _ in runs] == [(0, 2), (2, 5), (5, 6), (6, 7), (7, 9),
                                            (9, 10)]
    assert [math.copysign(1.0, r) for _, _, r in runs[2:4]] == [-1.0, 1.0]
    assert _constant_runs(v, 4) == [(0, 2, 1.0), (2, 4, 2.0)]
    assert _constant_runs(None, 7) == [(0, 7, None)]
    assert _constant_runs([], 0) == []


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
def test_reference_values_fly_as_the_reference_function(kind):
    """A reference given as a function of t (read before each frame) and as its values
    computed up front: the same thetas, bit for bit, on a reference that changes."""
    from jsbcub.axes import doublet_reference
    from jsbcub.kernel import start_at
    from jsbcub.native import NativePitchFlight
    fl = _flight(15.0, 150.0, "classical")
    ax, tr = AXES["pitch"], fl.trim
    spec = ControllerSpec("c", kind, -20.0, -6.0, -1.5, k1=1 / 0.087 if kind != "pid"
                          else None, k2=1.0 if kind != "pid" else None)
    sim = fl.sim
    dt = sim.dt

    def ref(t: float) -> float:
        return tr.theta_rad + doublet_reference(t)
    flown = []
    for how in ("function", "values"):
        sim.reset()
        start_at(sim, tr.state, tr.inputs)
        fl_ = NativePitchFlight(sim, axis_autopilot(ax, AxisLoop(ax, spec.build(ax)), tr),
                                {"theta": ref(0.0), "phi": tr.phi_rad,
                                 "airspeed": tr.airspeed_mps})
        if how == "function":
            flown.append(fl_.fly(1200, reference=ref))
        else:
            flown.append(fl_.fly(1200, reference_values=[ref(i * dt) for i in range(1200)]))
    (a, da), (b, db) = flown
    assert not da and not db and len(a) == len(b) == 1200
    assert [v.hex() for v in a] == [v.hex() for v in b]
    assert max(a) - min(a) > 0.05                         # the doublet was flown
    with pytest.raises(ValueError, match="reference_values"):
        fl_.fly(10, reference_values=[0.1] * 9)


def test_support_derivative_channels_follow_kd():
    """A support PID's derivative runs in its own channel, switched on only when its kd
    is not zero: with the design's PI support loops (kd = 0) it is off, and with kd set
    on the roll and airspeed PIDs the native flight still flies as the Python loops; every
    switch is off after the flight."""
    from jsbcub.axes import step_reference
    from jsbcub.kernel import STOP, SignalLog, offset_references, run_flight, start_at
    from jsbcub.native import NativePitchFlight
    fl = _flight(15.0, 150.0, "classical")
    ax, tr, sim = AXES["pitch"], fl.trim, fl.sim
    pid = ControllerSpec("p", "pid", -20.0, -6.0, -1.5)
    base = {"theta": tr.theta_rad, "phi": tr.phi_rad, "psi": float(tr.state[8]),
            "airspeed": tr.airspeed_mps}

    def loops(kd: float):
        ap = axis_autopilot(ax, AxisLoop(ax, pid.build(ax)), tr)
        ap.loops[0].outer.kd = kd
        ap.loops[2].pid.kd = kd / 10
        return ap
    sim.reset()
    start_at(sim, tr.state, tr.inputs)
    off = NativePitchFlight(sim, loops(0.0), {**base, "theta": base["theta"] + 0.087})
    assert set(off._switches.values()) == {0.0}
    for kd in (0.0, 0.3):
        sim.reset()
        start_at(sim, tr.state, tr.inputs)
        res = run_flight(sim, 960, loops=loops(kd),
                         references=offset_references(base, [("theta", step_reference)]),
                         logger=SignalLog(ax.index, "theta", base["theta"]), divergence=STOP)
        sim.reset()
        start_at(sim, tr.state, tr.inputs)
        flight = NativePitchFlight(sim, loops(kd), {**base, "theta": base["theta"] + 0.087})
        y, diverged = flight.fly(960, reference=lambda t: base["theta"] + 0.087)
        assert not diverged and not res.diverged
        assert np.max(np.abs(np.array(y) - res.log["signal"][1:])) <= TOL
        assert all(sim[k] == pytest.approx(0.0, abs=0.0) for k in flight._switches)
        if kd:
            assert set(flight._switches.values()) == {1.0}
            assert abs(sim["ap/roll-d"]) > 0.0          # the derivative state was flown
