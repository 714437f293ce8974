"""The flight kernel (jsbcub.kernel.run_flight): every flight of the package is one call of
it, and a caller is only its configuration -- the scenario runner, the GA objective, ANFIS
recording, validation and the linear model give exactly (bit for bit) what a direct kernel
call with the same configuration gives. Plus the kernel's own contracts: step order,
logger rows and decimation, the divergence policy."""

from __future__ import annotations

import math

import numpy as np
import pytest

import jsbcub.kernel as kernel
from jsbcub.autopilot import Measurement
from jsbcub.errors import DivergenceError
from jsbcub.flight import FlightRecorder, fly
from jsbcub.kernel import (
    RAISE,
    STOP,
    Divergence,
    SignalLog,
    offset_references,
    run_flight,
    start_at,
    turbulence_environment,
)
from jsbcub.loops import build_autopilot
from jsbcub.sim import SimulationDiverged, Simulator
from jsbcub.trim import trim

EXACT = {"rel": 0.0, "abs": 0.0}       # bit-identical: the kernel is the only loop


@pytest.fixture()
def kernel_calls(monkeypatch):
    """Every run_flight call made while the test runs: the plant's state at the call, the
    arguments and the result (callers import run_flight when they run)."""
    calls: list[dict] = []

    def spy(plant, steps, **kw):
        call = {"plant": plant, "x0": np.array(plant.state()), "steps": steps, **kw}
        calls.append(call)
        call["result"] = run_flight(plant, steps, **kw)
        return call["result"]
    monkeypatch.setattr(kernel, "run_flight", spy)
    return calls


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.tobytes() == b.tobytes()


# -- the kernel itself, on a toy plant -------------------------------------------------------
class _Toy:
    """x[7] (theta) counts steps; diverges at step `diverge_at`; logs what it is told."""

    dt = 0.5

    def __init__(self, diverge_at: int | None = None) -> None:
        self.k, self.diverge_at, self.calls = 0, diverge_at, []

    def state(self) -> np.ndarray:
        x = np.zeros(12)
        x[7] = self.k
        return x

    def measure(self, x):
        self.calls.append(("measure", float(x[7])))
        return Measurement(*x[3:12], h=-x[2], airspeed=15.0, alpha=0.0, beta=0.0)

    def set_inputs(self, u):
        self.calls.append(("set_inputs", list(u)))

    def step(self):
        self.k += 1
        self.calls.append(("step", self.k))
        if self.k == self.diverge_at:
            raise DivergenceError(f"toy diverged at t = {self.k * self.dt}", self.k * self.dt,
                                  ("theta",))
        return self.state()


class _Echo:
    """A loop set that commands the elevator with the theta reference."""

    def __init__(self) -> None:
        self.resets, self.seen = 0, []

    def reset(self) -> None:
        self.resets += 1

    def update(self, m, refs, dt):
        self.seen.append(refs["theta"])
        self.last_refs = dict(refs, inner=1.0)
        return [0.0, refs["theta"], 0.0, 0.0]


class _Env:
    def __init__(self) -> None:
        self.t: list[float] = []

    def reset(self, plant) -> None:
        self.t.append(-1.0)

    def apply(self, plant, t) -> None:
        plant.calls.append(("apply", t))
        self.t.append(t)


def test_one_step_is_environment_references_measure_command_step_in_that_order():
    plant, loops, env = _Toy(), _Echo(), _Env()
    refs = offset_references({"theta": 1.0}, [("theta", lambda t: 10 * t)])
    res = run_flight(plant, 2, loops=loops, references=refs, environment=env,
                     logger=SignalLog(7, "theta", -1.0))
    assert [c[0] for c in plant.calls] == ["apply", "measure", "set_inputs", "step"] * 2
    assert env.t == pytest.approx([-1.0, 0.0, 0.5])          # reset, then t = (i - 1) dt
    assert loops.resets == 1 and loops.seen == pytest.approx([1.0, 6.0])
    assert plant.calls[2][1] == pytest.approx([0.0, 1.0, 0.0, 0.0])
    log = res.log
    assert log["t"] == pytest.approx([0.0, 0.5, 1.0])
    assert log["signal"] == pytest.approx([0.0, 1.0, 2.0])
    assert log["reference"] == pytest.approx([-1.0, 1.0, 6.0])   # row 0: the initial value
    assert not res.diverged and res.steps == 2


def test_offset_references_add_offsets_to_the_base_in_a_fresh_dict():
    refs = offset_references({"theta": 0.1, "airspeed": 15.0},
                             [("theta", lambda t: t), ("theta", lambda t: 2.0),
                              ("airspeed", lambda t: -1.0)])
    a = refs(0.5)
    assert a == pytest.approx({"theta": 2.6, "airspeed": 14.0})
    a["theta"] = 99.0
    assert refs(0.5)["theta"] == pytest.approx(2.6)
    assert offset_references({"phi": 0.0})(3.0) == pytest.approx({"phi": 0.0})


class _Rows:
    """A logger that keeps (row, theta) pairs."""

    def __init__(self, phase: str, every: int) -> None:
        self.phase, self.every, self.rows = phase, every, []

    def start(self, flight):
        if self.phase == "after":
            self.rows.append((0, float(flight.x0[7])))
        return lambda row, x, refs: self.rows.append((row, float(x[7])))

    def finish(self, rows):
        return self.rows[:rows]


@pytest.mark.parametrize(("phase", "every", "expect"), [
    ("after", 1, [(0, 0.0), (1, 1.0), (2, 2.0), (3, 3.0), (4, 4.0), (5, 5.0)]),
    ("after", 2, [(0, 0.0), (1, 2.0), (2, 4.0)]),
    ("before", 1, [(0, 0.0), (1, 1.0), (2, 2.0), (3, 3.0), (4, 4.0)]),
    ("before", 2, [(0, 0.0), (1, 2.0), (2, 4.0)])])
def test_logger_rows_and_decimation(phase, every, expect):
    """"after": row 0 the start, row k after step k*every; "before": row k before step
    k*every + 1."""
    res = run_flight(_Toy(), 5, logger=_Rows(phase, every))
    assert res.log == expect


def test_divergence_raise_keeps_the_error_and_its_time_and_states():
    with pytest.raises(DivergenceError, match="toy diverged at t = 1.5") as ei:
        run_flight(_Toy(diverge_at=3), 10, logger=_Rows("after", 1), divergence=RAISE)
    assert ei.value.time_s == pytest.approx(1.5) and ei.value.states == ("theta",)


def test_divergence_raise_with_where_names_the_flight():
    pol = Divergence(where="a.toml", hint="the scenario is valid but its flight is not")
    with pytest.raises(DivergenceError) as ei:
        run_flight(_Toy(diverge_at=3), 10, divergence=pol)
    assert str(ei.value) == ("a.toml: toy diverged at t = 1.5; the scenario is valid but "
                             "its flight is not")
    assert ei.value.time_s == pytest.approx(1.5) and ei.value.states == ("theta",)


@pytest.mark.parametrize(("phase", "rows"), [("after", [(0, 0.0), (1, 1.0), (2, 2.0)]),
                                             ("before", [(0, 0.0), (1, 1.0), (2, 2.0)])])
def test_divergence_stop_returns_the_rows_up_to_the_last_finite_state(phase, rows):
    res = run_flight(_Toy(diverge_at=3), 10, logger=_Rows(phase, 1), divergence=STOP)
    assert res.diverged and res.steps == 2 and res.log == rows
    assert isinstance(res.error, DivergenceError) and res.error.time_s == pytest.approx(1.5)


def test_kernel_refuses_contradictory_configurations():
    with pytest.raises(ValueError, match="not both"):
        run_flight(_Toy(), 1, loops=_Echo(), references=lambda t: {"theta": 0.0},
                   inputs=lambda t, x: [0.0] * 4)
    with pytest.raises(ValueError, match="needs references"):
        run_flight(_Toy(), 1, loops=_Echo())
    with pytest.raises(ValueError, match="every"):
        run_flight(_Toy(), 1, logger=_Rows("after", 0))


# -- every caller is a configuration of the kernel -----------------------------------------
def _base(tr, sc):
    return {"theta": tr.theta_rad, "altitude": sc.altitude_m, "airspeed": sc.airspeed_mps,
            "heading": 0.0, "phi": 0.0, "beta": 0.0, "gamma": 0.0}


def test_a_scenario_is_one_kernel_flight_and_a_direct_call_gives_its_states(kernel_calls):
    from jsbcub.scenario import parse_scenario, run_scenario
    sc = parse_scenario({
        "name": "k", "duration_s": 3.0, "seed": 2,
        "controller": {"gains": "classical", "loops": [
            "heading_hold", "roll_attitude", "yaw_damper", "pitch_attitude_pid",
            "airspeed_hold"]},
        "command": [{"signal": "theta", "type": "step", "at_s": 0.5, "value": 0.05},
                    {"signal": "heading", "type": "ramp", "start_s": 0.0, "end_s": 2.0,
                     "value": 0.3}],
        "outputs": {"track": ["theta", "heading"]}})
    r = run_scenario(sc, turbulence=5)
    assert not r["diverged"] and len(kernel_calls) == 1
    got = kernel_calls[0]["result"].log
    sim = Simulator()
    tr = trim(sim, airspeed=15.0, altitude=150.0)
    start_at(sim, tr.state, tr.inputs)
    direct = run_flight(sim, 720, loops=build_autopilot(sc.loops, "classical", tr),
                        references=offset_references(_base(tr, sc),
                                                     [(c.signal, c) for c in sc.commands]),
                        environment=turbulence_environment(5),
                        logger=FlightRecorder(2)).log
    for name in ("time_s", "states", "commands", "surfaces", "air", "wind"):
        assert _same(getattr(direct, name), getattr(got, name)), name
    assert direct.references.keys() == got.references.keys()
    assert all(_same(direct.references[k], got.references[k]) for k in got.references)
    assert got.states.shape == (361, 12)          # 720 steps logged every 2nd


@pytest.mark.parametrize(("axis", "turbulence_seed"), [("roll", None), ("pitch", 5)])
def test_the_ga_objective_is_a_kernel_flight_and_a_direct_call_gives_its_cost(
        kernel_calls, axis, turbulence_seed):
    from jsbcub.ga import get_cost_function
    from jsbcub.tuning import (
        AXES,
        STEP_S,
        AxisCost,
        AxisLoop,
        ControllerSpec,
        _flight,
        axis_autopilot,
        gains_from_genes,
        step_reference,
    )
    ax = AXES[axis]
    genes = np.array([2.0, 4.0, 0.1])
    cost = AxisCost(axis, native=False)(genes)       # the Python loops: a kernel flight
    assert len(kernel_calls) == 1 and kernel_calls[0]["divergence"] is STOP
    # the default (pitch: the loops inside JSBSim, jsbcub.native) gives the same cost
    assert AxisCost(axis)(genes) == pytest.approx(cost, **EXACT)
    tr = _flight(15.0, 150.0, "classical").trim
    sim = Simulator()
    start_at(sim, tr.state, tr.inputs)
    base = {"theta": tr.theta_rad, "phi": tr.phi_rad, "psi": float(tr.state[8]),
            "airspeed": tr.airspeed_mps, "altitude": tr.altitude_m,
            "heading": float(tr.state[8]), "beta": 0.0}
    spec = ControllerSpec("c", "pid", *gains_from_genes(genes))
    res = run_flight(sim, int(round(STEP_S / sim.dt)),
                     loops=axis_autopilot(ax, AxisLoop(ax, spec.build(ax)), tr),
                     references=offset_references(base, [(ax.signal, step_reference)]),
                     logger=SignalLog(ax.index, ax.signal, base[ax.signal]), divergence=STOP)
    log, b = res.log, base[ax.signal]
    direct = get_cost_function("itae")(log["t"], log["reference"] - log["signal"],
                                       log["signal"] - b)
    assert math.isfinite(cost) and cost == pytest.approx(direct, **EXACT)
    if turbulence_seed is not None:          # the comparison's turbulent flights too
        from jsbcub.tuning import AxisFlight
        got = AxisFlight().fly(ax, spec, "step", turbulence_seed, native=False)
        sim = Simulator()
        start_at(sim, tr.state, tr.inputs)
        res = run_flight(sim, int(round(STEP_S / sim.dt)),
                         loops=axis_autopilot(ax, AxisLoop(ax, spec.build(ax)), tr),
                         references=offset_references(base, [(ax.signal, step_reference)]),
                         environment=turbulence_environment(turbulence_seed),
                         logger=SignalLog(ax.index, ax.signal, b), divergence=STOP)
        assert all(_same(res.log[k], got[k]) for k in ("t", "reference", "signal"))
        nat = AxisFlight().fly(ax, spec, "step", turbulence_seed)     # inside JSBSim
        assert all(_same(res.log[k], nat[k]) for k in ("t", "reference", "signal"))


def _diverging_after(monkeypatch, t_s: float) -> None:
    """Simulator.step and Simulator.advance (the kernel's step) raise after t_s."""
    for name in ("step", "advance"):
        real = getattr(Simulator, name)

        def step(self, *n, real=real):
            x = real(self, *n)
            if self.time_s > t_s:
                raise SimulationDiverged(self.time_s, ["theta", "q"])
            return x
        monkeypatch.setattr(Simulator, name, step)


def test_a_diverged_ga_flight_stops_and_costs_the_worst_penalty(monkeypatch):
    """The GA objective's policy is STOP: the flight ends at the divergence, its arrays
    up to there, and the cost is +inf (the GA's worst)."""
    from jsbcub.tuning import AXES, AxisCost, AxisFlight, classic_spec
    fl = AxisFlight()
    _diverging_after(monkeypatch, 0.2)
    res = fl.fly(AXES["pitch"], classic_spec(AXES["pitch"]), "step", native=False)
    assert res["diverged"] and len(res["t"]) == len(res["signal"]) > 1
    assert res["t"][-1] == pytest.approx(0.2, abs=2 * 1 / 240)
    assert np.all(np.isfinite(res["signal"]))
    assert AxisCost("pitch", native=False)(np.array([2.0, 5.0, 0.1])) == math.inf


def test_a_diverged_scenario_raises_naming_it_or_reports(monkeypatch):
    from jsbcub.resources import resolve_scenario
    from jsbcub.scenario import load_scenario, run_scenario
    sc = load_scenario(resolve_scenario("pitch_step"))
    _diverging_after(monkeypatch, 0.2)
    with pytest.raises(DivergenceError, match=r"pitch_step\.toml: simulation diverged at "
                                              r"t = 0\.20.* non-finite theta, q; the scenario "
                                              r"is valid") as ei:
        run_scenario(sc)
    assert ei.value.time_s == pytest.approx(0.2, abs=1 / 240)
    assert ei.value.states == ("theta", "q")
    r = run_scenario(sc, on_divergence="report")
    assert r["diverged"] and "non-finite theta, q" in r["error"] and r["metrics"] == {}


def test_anfis_recording_is_one_kernel_flight_per_flight(kernel_calls):
    from jsbcub.anfis.data import _Samples, record_dataset
    ds = record_dataset("pitch", seed=4, n_flights=2, flight_duration_s=3.0)
    assert len(kernel_calls) == 2
    for k, call in enumerate(kernel_calls):
        sim = Simulator()
        tr = trim(sim, airspeed=15.0, altitude=150.0)
        start_at(sim, tr.state, tr.inputs)
        assert _same(call["x0"], sim.state())          # the flight started at the trim
        # the same loop set, references and environment: the kernel resets both
        log = run_flight(sim, call["steps"], loops=call["loops"],
                         references=call["references"], environment=call["environment"],
                         logger=_Samples(call["loops"], 6)).log
        rows = ds.flight == k
        assert _same(np.array(log.x), ds.X[rows]) and _same(np.array(log.y), ds.Y[rows])
        assert _same(np.array(log.t), ds.time_s[rows])
    assert ds.time_s[1] == pytest.approx(6 / 240)        # every 6th step, before the step


def test_validation_and_plain_flights_are_kernel_flights(kernel_calls, reference):
    from jsbcub.validation import run_doublets
    sim, tr, lin, _ = reference
    cases = run_doublets(sim, tr, lin, (1.0,), surfaces=("elevator", "rudder"),
                         duration_s=1.0)
    assert len(kernel_calls) == len(cases) == 2
    assert all(c["inputs"] is not None and c["loops"] is None for c in kernel_calls)
    logs = []
    for flight in (lambda s: fly(s, 1.0, lambda t, x: [0.0, 0.02, 0.0, 0.0], log_every=3),
                   lambda s: run_flight(s, 240, inputs=lambda t, x: [0.0, 0.02, 0.0, 0.0],
                                        logger=FlightRecorder(3)).log):
        s = Simulator()             # a fresh instance: a reused one keeps its engine state
        start_at(s, tr.state, tr.inputs)
        logs.append(flight(s))
    a, b = logs
    assert _same(a.states, b.states) and _same(a.surfaces, b.surfaces)
    assert a.states.shape == (81, 12)


def test_the_linear_model_flies_the_same_autopilot_through_the_kernel(kernel_calls,
                                                                     reference):
    """One Autopilot object flies the linear model and JSBSim: the same kernel loop calls
    its update with a Measurement of each plant's state, and the two pitch responses
    agree."""
    from jsbcub.linear_sim import LinearSimulation
    sim, tr, lin, _ = reference
    ap = build_autopilot(["pitch_attitude_pid", "airspeed_hold"], "classical", tr)
    seen: list[type] = []
    update = ap.update

    def counting(m, refs, dt):
        seen.append(type(m))
        return update(m, refs, dt)
    ap.update = counting                      # the kernel binds loops.update
    refs = {"theta": tr.theta_rad + 0.03, "airspeed": tr.airspeed_mps}
    ls = LinearSimulation(lin, tr, dt=sim.dt)
    llog = ls.fly(ap, lambda t: refs, 2.0)
    n_linear = len(seen)
    start_at(sim, tr.state, tr.inputs)
    nlog = fly(sim, 2.0, autopilot=ap, references=lambda t: refs)
    start_at(sim, tr.state, tr.inputs)
    assert [c["plant"] for c in kernel_calls] == [ls, sim]
    assert all(c["loops"] is ap for c in kernel_calls)
    assert n_linear == 481 and len(seen) == 481 + 480     # rows 0..480 before each step
    assert set(seen) == {Measurement}
    assert llog.time_s[-1] == pytest.approx(nlog.time_s[-1], abs=1e-9)
    th_l, th_n = llog.signal("theta"), nlog.signal("theta_rad")
    assert th_l[-1] == pytest.approx(th_n[-1], abs=0.003)            # rad, at 2 s
    assert th_l[-1] - tr.theta_rad == pytest.approx(0.03, abs=0.006)


def test_a_diverged_linear_flight_is_a_divergence_error_with_its_time(reference):
    from jsbcub.linear_sim import LinearSimulation, LinearSimulationDiverged
    _, tr, lin, _ = reference
    ls = LinearSimulation(lin, tr)
    ap = build_autopilot(["pitch_attitude_pid"], "classical", tr)
    with pytest.raises(LinearSimulationDiverged, match="linear simulation diverged at "
                                                      "t = 0.000 s") as ei:
        ls.fly(ap, lambda t: {"theta": 0.0}, 1.0, dx0=np.full(12, np.nan))
    assert isinstance(ei.value, DivergenceError) and isinstance(ei.value, FloatingPointError)
    assert ei.value.time_s == pytest.approx(0.0) and "theta" in ei.value.states
