"""The flight kernel: the one step loop that every flight of jsbcub runs.

Scenarios (:func:`jsbcub.scenario.run_scenario`), the GA objective and the chapter-6
comparison (:meth:`jsbcub.axes.AxisFlight.fly`), ANFIS data recording
(:func:`jsbcub.anfis.data.record_dataset`), validation flights and plain logged flights
(:func:`jsbcub.flight.fly`) and the linear model
(:meth:`jsbcub.linear_sim.LinearSimulation.fly`) all call :func:`run_flight`; each is a
configuration of it. Step ``i`` (1..steps) at ``t = (i - 1) dt`` does, in this order::

    environment.apply(plant, t)                      wind, gusts, turbulence at the state
    refs = references(t)                             closed loop: the loop set's inputs
    m = measurement of the current state             (Simulator: its measurer, the numbers
                                                      of Measurement.from_sim)
    plant.set_inputs(loops.update(m, refs, dt))      or open loop: inputs(t, x)
    a "before" logger samples here                   (the state and the command it gets)
    x = plant.step()                                 DivergenceError at a non-finite state
    an "after" logger samples here                   (the state the step reached)

This order is the arithmetic of every committed result: a change to it changes them.
What varies is passed in as small objects:

* the plant: a :class:`~jsbcub.sim.Simulator`, or any object with ``dt``, ``state()``,
  ``measure(x) -> Measurement``, ``set_inputs(u)`` and ``step() -> x`` (the linear model);
* references: a callable of t returning the references (SI, rad), e.g. :func:`offset_references`
  (base values plus offsets of t); the loop set must not change the mapping it is given
  (:class:`~jsbcub.autopilot.Autopilot` copies it);
* the loop set (`loops`): an Autopilot, or anything with ``reset()``,
  ``update(m, refs, dt) -> [throttle, elevator, aileron, rudder]`` deltas and
  ``last_refs`` (the references with the inner loops' own); or open-loop `inputs(t, x)`;
* the logger: which signals are recorded and at which decimation (:class:`Logger`;
  :class:`SignalLog` here, :class:`jsbcub.flight.FlightRecorder` for a full
  :class:`~jsbcub.flight.FlightLog`, the linear model's own); none records nothing;
* the divergence policy (:class:`Divergence`): raise the DivergenceError (time and
  states), optionally naming the flight, or stop the flight and report it
  (:attr:`FlightResult.diverged`; the GA objective turns that into its +inf cost).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from .autopilot import Measurement
from .errors import DivergenceError

__all__ = ["run_flight", "FlightResult", "Divergence", "RAISE", "STOP", "offset_references",
           "Logger", "SignalLog", "FlightSetup", "start_at", "turbulence_config",
           "turbulence_environment", "MODERATE_W20_MPS"]

MODERATE_W20_MPS = 30 * 0.514444
"""MIL-F-8785C low-altitude "moderate" turbulence: the wind at 20 ft is 30 kt (m/s)."""


def offset_references(base: Mapping[str, float],
                      offsets: Sequence[tuple[str, Callable[[float], float]]] = ()
                      ) -> Callable[[float], dict[str, float]]:
    """References as a function of t: `base` (signal -> value, SI) plus, for each
    ``(signal, f)`` of `offsets` in order, ``f(t)`` added to that signal (several offsets
    on one signal add up; the signal must be in `base`). Every call returns a fresh dict.
    A closure, not an object with attributes: it runs at every step of the GA objective."""
    base = dict(base)
    offsets = tuple(offsets)
    if len(offsets) == 1:
        ((sig, f),) = offsets

        def references(t: float) -> dict[str, float]:
            r = dict(base)
            r[sig] = r[sig] + f(t)
            return r
    else:
        def references(t: float) -> dict[str, float]:
            r = dict(base)
            for s, g in offsets:
                r[s] = r[s] + g(t)
            return r
    return references


@dataclass(frozen=True)
class Divergence:
    """What a flight does at its first non-finite state (a DivergenceError of the plant).

    stop=False (:data:`RAISE`): raise it -- as it is, or, with `where`, as a DivergenceError
    ``"<where>: <error>; <hint>"`` carrying the same time and states. stop=True
    (:data:`STOP`): end the flight there and return its rows up to the last finite sample,
    :attr:`FlightResult.diverged` true and the error in :attr:`FlightResult.error`."""

    stop: bool = False
    where: str = ""
    hint: str = ""

    def handle(self, err: DivergenceError) -> None:
        """Raise `err` (or its named form), or return when the policy stops the flight."""
        if self.stop:
            return
        if not self.where:
            raise err
        msg = f"{self.where}: {err}" + (f"; {self.hint}" if self.hint else "")
        raise DivergenceError(msg, err.time_s, err.states) from None


RAISE = Divergence()
STOP = Divergence(stop=True)


@dataclass(frozen=True)
class FlightSetup:
    """What a logger is told at the start of a flight."""

    plant: Any
    steps: int
    x0: np.ndarray
    loops: Any
    references: Callable[[float], Mapping[str, float]] | None


class Logger(Protocol):
    """Records the rows of a flight.

    `phase` "after": row 0 is the initial state (written by :meth:`start`), row k the
    state after step ``k * every``. "before": row k is the state before step
    ``k * every + 1`` with the command the loop set has just set for that step (so a log of
    rows 0..n at every step flies n + 1 steps). :meth:`start` returns the function the
    kernel calls at each sampled row, ``record(row, x, refs)`` with the references given
    to the loop set that step (None in open loop); :meth:`finish` returns the log of the
    first `rows` rows (fewer than planned when the flight stopped at a divergence)."""

    every: int
    phase: str

    def start(self, flight: FlightSetup) -> Callable[[int, np.ndarray, Any], None]: ...

    def finish(self, rows: int) -> Any: ...


class SignalLog:
    """One state and one reference after every step, time ``row * dt`` (the GA
    objective's log).

    `index`: the state's index in the 12-vector; `reference`: the references' key; row 0
    holds `initial_reference` (no step has used a reference yet). :meth:`finish` returns
    ``{"t", "reference", "signal"}`` arrays."""

    phase = "after"
    every = 1

    def __init__(self, index: int, reference: str, initial_reference: float) -> None:
        self.index, self.reference, self.initial = index, reference, initial_reference

    def start(self, flight: FlightSetup) -> Callable[[int, np.ndarray, Any], None]:
        rows = flight.steps + 1
        self.t, self.r, self.y = np.empty(rows), np.empty(rows), np.empty(rows)
        t, r, y, idx, key = self.t, self.r, self.y, self.index, self.reference
        dt = flight.plant.dt
        t[0], r[0], y[0] = 0.0, self.initial, flight.x0[idx]

        def record(k: int, x: np.ndarray, refs: Mapping[str, float]) -> None:
            t[k], r[k], y[k] = k * dt, refs[key], x[idx]
        return record

    def finish(self, rows: int) -> dict[str, np.ndarray]:
        return {"t": self.t[:rows], "reference": self.r[:rows], "signal": self.y[:rows]}


@dataclass
class FlightResult:
    """The outcome of :func:`run_flight`: the logger's log (None without a logger), the
    number of steps flown without divergence, and the divergence if the policy stopped."""

    log: Any
    steps: int
    diverged: bool = False
    error: DivergenceError | None = None


def run_flight(plant: Any, steps: int, *, loops: Any = None,
               references: Callable[[float], Mapping[str, float]] | None = None,
               inputs: Callable[[float, np.ndarray], Sequence[float]] | None = None,
               environment: Any = None, logger: Logger | None = None,
               divergence: Divergence = RAISE) -> FlightResult:
    """Fly `plant` for `steps` steps of ``plant.dt`` from its current state (module
    docstring: the order of one step). Closed loop: `loops` and `references`; open loop:
    `inputs(t, x)`, pilot commands added to the trim; neither: hands off. `environment`:
    ``reset(plant)`` at the start, ``apply(plant, t)`` before every step. The loop set is
    reset at the start too."""
    if inputs is not None and loops is not None:
        raise ValueError("give either open-loop inputs or a loop set, not both")
    if loops is not None and references is None:
        raise ValueError("a loop set needs references(t)")
    before = logger is not None and logger.phase == "before"
    if logger is not None and logger.phase not in ("before", "after"):
        raise ValueError(f"logger phase {logger.phase!r}; valid: 'after', 'before'")
    if logger is not None and not (isinstance(logger.every, int) and logger.every >= 1):
        raise ValueError(f"logger every = {logger.every!r}; valid: an integer >= 1")
    dt = plant.dt
    if environment is not None:
        environment.reset(plant)
    if loops is not None:
        loops.reset()
    x = plant.state()
    record = None
    if logger is not None:
        record = logger.start(FlightSetup(plant, steps, x, loops, references))
    # i % every is never 0 for i <= steps when nothing samples after the step
    every = logger.every if logger is not None else steps + 1
    after_every = steps + 1 if before else every
    # bound once: this loop is the GA objective's hot path
    apply = environment.apply if environment is not None else None
    update = loops.update if loops is not None else None
    set_inputs, step = plant.set_inputs, plant.step
    if inputs is None and hasattr(plant, "advance"):
        step = plant.advance        # the state as Python floats, no array per step
    measure = getattr(plant, "measure", None)
    read = None
    if measure is None:
        if hasattr(plant, "measurer"):        # a Simulator: one read of nodes per step
            read = plant.measurer(Measurement)
        else:                                 # any plant with air_data(): from_sim
            air_data, from_sim = plant.air_data, Measurement.from_sim

            def measure(x: np.ndarray) -> Measurement:
                return from_sim(x, air_data())
    refs = None
    i = 0
    try:
        for i in range(1, steps + 1):
            tk = (i - 1) * dt
            if apply is not None:
                apply(plant, tk)
            if update is not None:
                refs = references(tk)
                m = read() if read is not None else measure(x)
                set_inputs(update(m, refs, dt))
            elif inputs is not None:
                set_inputs(inputs(tk, x))
            if before and (i - 1) % every == 0:
                record((i - 1) // every, x, refs)
            x = step()
            if i % after_every == 0:
                record(i // every, x, refs)
    except DivergenceError as e:
        divergence.handle(e)
        # the rows sampled up to the failed step: row 0 and those after steps 1..i-1
        # ("after"), or those before steps 1..i ("before")
        log = logger.finish((i - 1) // every + 1) if logger is not None else None
        return FlightResult(log, i - 1, True, e)
    rows = ((steps - 1) // every + 1 if steps else 0) if before else steps // every + 1
    return FlightResult(logger.finish(rows) if logger is not None else None, steps)


def start_at(sim: Any, state: Sequence[float], trim_inputs: Sequence[float]) -> None:
    """Put `sim` at `state` with the surfaces at `trim_inputs`, those in the FCS trim
    channels and the pilot commands zero, and start time integration there."""
    sim.set_state(state, trim_inputs)
    sim.set_trims(trim_inputs)
    sim.set_inputs((0.0, 0.0, 0.0, 0.0))
    sim.start_flight()


def turbulence_config(seed: int, w20_mps: float = MODERATE_W20_MPS) -> dict[str, Any]:
    """The environment table entry (``[environment] turbulence``) of MIL-F-8785C Dryden
    turbulence with `seed`, W20 `w20_mps` (default moderate)."""
    return {"model": "dryden", "w20_mps": w20_mps, "seed": int(seed)}


def turbulence_environment(seed: int, w20_mps: float = MODERATE_W20_MPS) -> Any:
    """An :class:`~jsbcub.environment.Environment` of that turbulence alone."""
    from .environment import Environment
    return Environment.from_dict({"turbulence": turbulence_config(seed, w20_mps)})

