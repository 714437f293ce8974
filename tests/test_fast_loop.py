"""The closed loop's fast path (issue 13) gives the reference's numbers bit for bit.

The reference implementations below are the code before the speed-up (numpy 1x1 matrix
products in the first-order filter, min/max clipping and FuzzyGains in the fuzzy PID,
`saturate` calls in the PID, `Measurement.from_sim(state, air_data())` in the kernel, the
FlightRecorder's public-method reads). Bit-identity is asserted on the IEEE bit patterns
(`float.hex`), i.e. a tolerance of zero: the GA's costs and every committed flight depend on
it (the same seed gives the same GA run on every backend).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jsbcub import autopilot as ap_mod
from jsbcub import axes as axes_mod
from jsbcub.controllers import PID, LTIFilter, washout
from jsbcub.controllers.base import saturate
from jsbcub.controllers.fuzzy_pid import FuzzyPID


def hexes(values) -> list[str]:
    return [float(v).hex() for v in np.ravel(values)]


# -- reference controllers (the code before the speed-up) --------------------------------
class RefPID(PID):
    def update(self, reference, measurement, dt):
        e = reference - measurement
        sig = e if self.derivative_on == "error" else -measurement
        if self._prev is None:
            self._prev = sig
        self.d_state = (self.d_state + self.n * (sig - self._prev)) / (1.0 + self.n * dt)
        self._prev = sig
        v = self.kp * (self.b * reference - measurement) + self.ki * self.integral + \
            self.kd * self.d_state
        u = saturate(v, self.lo, self.hi)
        if self.ki != 0.0:
            if self.windup == "back-calculation":
                self.integral += dt * (e + (u - v) / (self.ki * self.tt))
            elif self.windup == "clamp":
                if u == v or (u > v) == (self.ki * e > 0):
                    self.integral += dt * e
            else:
                self.integral += dt * e
        self.last_output = u
        return u


class RefLTI(LTIFilter):
    def filter(self, x, dt):
        if dt != self._dt:
            self._discretise(dt)
        Ad, Bd, Cd, Dd = self._m
        y = float(Cd @ self._x) + Dd * x if self._x.size else Dd * x
        if self._x.size:
            self._x = Ad @ self._x + Bd * x
        return saturate(y, self.lo, self.hi)


def ref_washout(k, cutoff, **kw):
    return RefLTI([k, 0.0], [1.0, cutoff], name="washout", **kw)


class RefFuzzyPID(FuzzyPID):
    stepper = None          # the native bench then calls update, not the fused closure

    def __init__(self, *a, **kw):
        super().__init__(*a, **kw)
        p = self.pid
        self.pid = RefPID(p.kp, p.ki, p.kd, n=p.n, lo=p.lo, hi=p.hi,
                          derivative_on=p.derivative_on, b=p.b)

    def update(self, reference, measurement, dt):
        e = reference - measurement
        de = 0.0 if self._e_prev is None else (e - self._e_prev) / dt
        self._e_prev = e
        en = min(1.0, max(-1.0, self.k1 * e))
        den = min(1.0, max(-1.0, self.k2 * de))
        a = self.surface.evaluate(en, den)
        cp, ci, cd = self.authority
        p = self.pid
        p.kp = self.kp0 * (1.0 + cp * a.kp)
        p.ki = self.ki0 * (1.0 + ci * a.ki)
        p.kd = self.kd0 * (1.0 + cd * a.kd)
        self.gains = (p.kp, p.ki, p.kd)
        return p.update(reference, measurement, dt)


# -- controllers alone ---------------------------------------------------------------------
@pytest.mark.parametrize("windup", ["back-calculation", "clamp", "none"])
@pytest.mark.parametrize("on", ["error", "measurement"])
def test_pid_update_bit_identical(windup, on):
    rng = np.random.default_rng(3)
    args = dict(kp=-3.1, ki=-7.7, kd=-0.4, n=50.0, lo=-0.3, hi=0.3, derivative_on=on,
                windup=windup, b=0.7)
    fast, ref = PID(**args), RefPID(**args)
    out_f, out_r = [], []
    for r, y in rng.normal(0.0, 0.2, (2000, 2)):        # saturates often
        out_f.append(fast.update(r, y, 1 / 240))
        out_r.append(ref.update(r, y, 1 / 240))
    assert hexes(out_f) == hexes(out_r)
    assert hexes([fast.integral, fast.d_state]) == hexes([ref.integral, ref.d_state])


def test_first_order_filter_scalar_path_bit_identical_with_dt_change():
    rng = np.random.default_rng(4)
    fast = washout(0.8, 1.3, lo=-0.35, hi=0.35)
    ref = ref_washout(0.8, 1.3, lo=-0.35, hi=0.35)
    out_f, out_r = [], []
    for i, x in enumerate(rng.normal(0.0, 1.0, 1500)):
        dt = 1 / 240 if i < 700 else 1 / 100             # re-discretised mid-flight
        out_f.append(fast.filter(x, dt))
        out_r.append(ref.filter(x, dt))
    assert hexes(out_f) == hexes(out_r)
    assert max(abs(v) for v in out_f) > 0.35 - 1e-12          # the limits were reached
    fast.reset()      # first output to a 0.3 step: 0.3 D, D = k / (1 + cutoff dt / 2) (Tustin)
    assert fast.filter(0.3, 1 / 240) == pytest.approx(0.3 * 0.8 / (1 + 1.3 / 480), rel=1e-12)


def test_fuzzy_pid_update_bit_identical():
    rng = np.random.default_rng(5)
    args = (-20.0, -60.0, -1.5, 1 / 0.087, 1.0)
    kw = dict(n=50.0, lo=-0.436, hi=0.436)
    fast, ref = FuzzyPID(*args, **kw), RefFuzzyPID(*args, **kw)
    out_f, out_r = [], []
    y = 0.0
    for r in rng.normal(0.0, 0.15, 3000):               # e beyond 1/K1: clipped inputs
        y += 0.02 * (r - y)
        out_f.append(fast.update(r, y, 1 / 240))
        out_r.append(ref.update(r, y, 1 / 240))
    assert hexes(out_f) == hexes(out_r)
    assert hexes(fast.gains) == hexes(ref.gains)
    g = fast.surface.evaluate(0.3, -0.2)
    assert hexes(g) == hexes(fast.surface.evaluate_floats(0.3, -0.2))


@pytest.mark.parametrize("on", ["error", "measurement"])
def test_fuzzy_pid_stepper_is_update_bit_for_bit(on):
    """FuzzyPID.stepper (the native bench's fused closure) gives the reference update's
    outputs exactly, from a fresh controller and from one mid-flight, and leaves the
    controller's own state alone."""
    rng = np.random.default_rng(6)
    args = (-20.0, -60.0, -1.5, 1 / 0.087, 1.0)
    kw = dict(n=50.0, lo=-0.436, hi=0.436, derivative_on=on, b=0.8)
    fused, ref = FuzzyPID(*args, **kw), RefFuzzyPID(*args, **kw)
    for r, y in rng.normal(0.0, 0.05, (50, 2)):       # both mid-flight, the same state
        fused.update(r, y, 1 / 240)
        ref.update(r, y, 1 / 240)
    state = hexes([fused.pid.integral, fused.pid.d_state, fused._e_prev])
    step = fused.stepper()
    out_f, out_r = [], []
    y = 0.0
    for r in rng.normal(0.0, 0.15, 3000):
        y += 0.02 * (r - y)
        out_f.append(step(r, y, 1 / 240))
        out_r.append(ref.update(r, y, 1 / 240))
    assert hexes(out_f) == hexes(out_r)
    assert sum(abs(u) >= 0.436 for u in out_f) > 10          # the saturation acted
    assert hexes([fused.pid.integral, fused.pid.d_state, fused._e_prev]) == state


# -- the simulator's reads -----------------------------------------------------------------
@pytest.fixture(scope="module")
def flown():
    from jsbcub.sim import Simulator
    from jsbcub.trim import trim
    sim = Simulator()
    tr = trim(sim)
    sim.set_wind_ned((1.0, -2.0, 0.3))
    sim.set_gust_rates((0.01, -0.02, 0.005))
    sim.set_inputs((0.05, -0.02, 0.01, 0.004))
    x = sim.step(100)
    return sim, tr, x


def test_measurer_is_from_sim_bit_for_bit(flown):
    sim, _, x = flown
    m_fast = sim.measurer(ap_mod.Measurement)()
    m_ref = ap_mod.Measurement.from_sim(x, sim.air_data())
    fields = ("u", "v", "w", "phi", "theta", "psi", "p", "q", "r", "h", "airspeed",
              "alpha", "beta")
    assert hexes([getattr(m_fast, f) for f in fields]) == \
        hexes([getattr(m_ref, f) for f in fields])
    assert m_fast.airspeed == pytest.approx(15.0, abs=3.0)


def test_log_reader_is_the_public_reads(flown):
    sim = flown[0]
    from jsbcub.flight import _log_row
    assert hexes(sim.log_reader()()) == hexes(_log_row(sim)())
    assert len(sim.log_reader()()) == 21


def test_airspeed_altitude_is_air_data_bit_for_bit(flown):
    """The environment's per-step read (Environment.apply) against the dict it replaced,
    and the gust rates written back read as given."""
    sim = flown[0]
    ad = sim.air_data()
    assert hexes(sim.airspeed_altitude()) == hexes([ad["airspeed_mps"], ad["altitude_m"]])
    assert sim.airspeed_altitude()[1] == pytest.approx(150.0, abs=30.0)
    sim.set_gust_rates(np.array([0.01, -0.02, 0.005]))
    assert hexes(sim.gust_rates()) == hexes([0.01, -0.02, 0.005])
    with pytest.raises(ValueError):
        sim.set_gust_rates((0.01, 0.02))


# -- whole flights: the GA objective and a scenario ----------------------------------------
class _NoFastReads:
    """Hides the Simulator's fast reads, so the kernel and the recorder take the reference
    path (Measurement.from_sim(state, air_data()), the public-method log row)."""

    measurer = property(lambda self: (_ for _ in ()).throw(AttributeError("measurer")))
    advance = property(lambda self: (_ for _ in ()).throw(AttributeError("advance")))
    log_reader = property(lambda self: (_ for _ in ()).throw(AttributeError("log_reader")))


@pytest.fixture
def reference_path(monkeypatch):
    """Every controller of the bench and the support loops as the reference code, and the
    reference reads."""
    import jsbcub.sim as sim_mod
    from jsbcub.sim import Simulator
    monkeypatch.setattr(ap_mod, "PID", RefPID)
    monkeypatch.setattr(ap_mod, "washout", ref_washout)
    monkeypatch.setattr(ap_mod, "LTIFilter", RefLTI)
    monkeypatch.setattr(axes_mod, "PID", RefPID)
    monkeypatch.setattr(axes_mod, "FuzzyPID", RefFuzzyPID)
    monkeypatch.setattr(sim_mod, "Simulator", type("RefSimulator", (_NoFastReads, Simulator),
                                                   {}))


@pytest.mark.parametrize("kind", ["pid", "fuzzy-pid"])
def test_ga_objective_costs_bit_identical(kind, request):
    from jsbcub.tuning import AxisCost
    k1k2 = (1 / 0.087, 1.0) if kind == "fuzzy-pid" else (None, None)
    genes = [np.array([20.0, 60.0, 1.5]), np.array([45.0, 140.0, 4.5])]
    cost = AxisCost("pitch", kind, k1=k1k2[0], k2=k1k2[1])
    fast = [cost(x) for x in genes]
    request.getfixturevalue("reference_path")
    ref = [cost(x) for x in genes]
    assert hexes(fast) == hexes(ref)
    assert all(math.isfinite(c) and 0 < c < 1 for c in fast)


def test_scenario_flight_log_bit_identical(request):
    from jsbcub.kernel import run_flight
    from jsbcub.resources import resolve_scenario
    from jsbcub.scenario import load_scenario, run_scenario
    sc = load_scenario(resolve_scenario("heading_90"))
    logs = []

    def capture(*a, **kw):
        res = run_flight(*a, **kw)
        logs.append(res.log)
        return res
    mp = pytest.MonkeyPatch()
    import jsbcub.kernel as kernel_mod
    mp.setattr(kernel_mod, "run_flight", capture)
    try:
        fast = run_scenario(sc)
        request.getfixturevalue("reference_path")
        ref = run_scenario(sc)
    finally:
        mp.undo()
    assert fast["metrics"] == ref["metrics"]
    a, b = logs
    for name in ("time_s", "states", "commands", "surfaces", "air", "wind"):
        assert hexes(getattr(a, name)) == hexes(getattr(b, name)), name
    assert sorted(a.references) == sorted(b.references)
    for k in a.references:
        assert hexes(a.references[k]) == hexes(b.references[k]), k
    assert abs(a.signal("psi_rad")[-1] - math.pi / 2) < 0.05   # the turn was flown


def test_reused_instance_flies_bit_for_bit_as_a_new_one():
    """AxisFlight's default: one instance reset (Simulator.reset) for every flight. The
    same bits as a new instance per flight (reuse_instance=False), also after a turbulent
    flight and a flight of another controller on the same instance; the GA cost too."""
    from jsbcub.axes import AXES, ControllerSpec, _flight
    from jsbcub.tuning import AxisCost
    fl = _flight(15.0, 150.0, "classical")
    ax = AXES["pitch"]
    pid = ControllerSpec("a", "pid", -20.0, -60.0, -1.5)
    fz = ControllerSpec("b", "fuzzy-pid", -20.0, -60.0, -1.5, k1=1 / 0.087, k2=1.0)
    fresh = [fl.fly(ax, s, "step", reuse_instance=False) for s in (pid, fz)]
    fresh_turb = fl.fly(ax, pid, "doublet", turbulence_seed=4, reuse_instance=False)
    reused_turb = fl.fly(ax, pid, "doublet", turbulence_seed=4)
    reused = [fl.fly(ax, s, "step") for s in (pid, fz)]
    for a, b in zip(fresh + [fresh_turb], reused + [reused_turb], strict=True):
        assert not a["diverged"] and not b["diverged"]
        assert hexes(a["signal"]) == hexes(b["signal"])
        assert np.ptp(a["signal"]) > 0.05            # a real response was compared
    genes = np.array([30.0, 90.0, 2.0])
    for kind in ("pid", "fuzzy-pid"):
        c_fresh = AxisCost("pitch", kind, k1=12.0, k2=1.0, reuse_instance=False)(genes)
        c_reuse = AxisCost("pitch", kind, k1=12.0, k2=1.0)(genes)
        assert hexes([c_reuse]) == hexes([c_fresh])


def test_property_catalog_cache_follows_the_aircraft_folder(tmp_path):
    """The catalog is read once per version of the aircraft folder: a file changed in it
    (a re-rendered aircraft) changes the key, so a new instance reads it again."""
    import os
    import shutil

    from jsbcub.resources import aircraft_dir
    from jsbcub.sim import Simulator, _tree_key
    root = tmp_path / "aircraft"
    shutil.copytree(aircraft_dir() / "j3cub", root / "j3cub")
    a = Simulator(aircraft_root=root)
    k0 = _tree_key(str(root / "j3cub"))
    xml = root / "j3cub" / "j3cub.xml"
    st = xml.stat()
    os.utime(xml, ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))
    assert _tree_key(str(root / "j3cub")) != k0
    b = Simulator(aircraft_root=root)
    assert a.has_property("velocities/vt-fps") and b.has_property("velocities/vt-fps")
    assert not b.has_property("velocities/no-such-property")
