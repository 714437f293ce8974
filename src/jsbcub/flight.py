"""Time-domain flight of the nonlinear JSBSim model, logged in SI units.

A :class:`FlightLog` holds, per sample: time (s), the 12 states, the pilot commands, the
surface positions, air data (airspeed, alpha, beta, altitude, rpm, thrust), the wind JSBSim
actually applied (NED, steady + gust + turbulence, m/s) with the rotational gust (body,
rad/s), and the references of a closed-loop flight. It writes itself to CSV atomically, the
unit in every column name (``t_s``, ``theta_rad``, ``q_radps``, ``cmd_elevator_delta_rad``,
``ref_theta_rad``), and knows how to plot itself.

A flight is driven by at most one of: `command(t, x)` (open loop, pilot commands added to
the trim) or an autopilot with `references(t)`; an environment (:mod:`jsbcub.environment`)
is applied before every step. :func:`fly` is one configuration of the flight kernel
(:func:`jsbcub.kernel.run_flight`); :class:`FlightRecorder` is the kernel's logger of a
:class:`FlightLog`.
"""

from __future__ import annotations

import csv
import math
import numbers
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .io import atomic_write
from .sim import Simulator
from .state import (  # AIR_NAMES, WIND_NAMES: here for the log's readers
    AIR_NAMES,
    INPUT_COLUMNS,
    INPUT_NAMES,
    STATE_COLUMNS,
    STATE_NAMES,
    WIND_NAMES,
)

MAX_DURATION_S = 3600.0
"""Longest flight :func:`fly` flies (its log is allocated before the first step)."""

__all__ = ["FlightLog", "FlightRecorder", "fly", "AIR_NAMES", "WIND_NAMES", "REF_UNITS",
           "TIME_COLUMN", "CMD_COLUMNS", "POS_COLUMNS", "ref_column"]

TIME_COLUMN = "t_s"
#: Pilot commands: increments from the trim (the FCS adds the trim offsets).
CMD_COLUMNS = tuple(f"cmd_{n}_delta_{c.rsplit('_', 1)[1]}"
                    for n, c in zip(INPUT_NAMES, INPUT_COLUMNS, strict=True))
#: Actuator positions, absolute (throttle 0..1, surfaces rad).
POS_COLUMNS = tuple(f"pos_{c}" for c in INPUT_COLUMNS)
#: Unit suffix of each reference signal's column (``ref_theta_rad``).
REF_UNITS = {"theta": "rad", "altitude": "m", "airspeed": "mps", "heading": "rad",
             "phi": "rad", "beta": "rad", "gamma": "rad", "psi": "rad"}
# names of earlier versions and the bare state names, still accepted by FlightLog.signal
_ALIASES = {"time_s": TIME_COLUMN, "rpm": "propeller_rpm", "wind_north_mps": "wind_n_mps",
            "wind_east_mps": "wind_e_mps", "wind_down_mps": "wind_d_mps",
            **dict(zip(STATE_NAMES, STATE_COLUMNS, strict=True)),
            **{f"cmd_{n}": c for n, c in zip(INPUT_NAMES, CMD_COLUMNS, strict=True)},
            **{f"pos_{n}": c for n, c in zip(INPUT_NAMES, POS_COLUMNS, strict=True)}}


# column-name suffix -> unit (FlightLog.units)
_UNITS = {"s": "s", "m": "m", "mps": "m/s", "rad": "rad", "radps": "rad/s", "frac": "-",
          "n": "N", "rpm": "rpm"}


def ref_column(key: str) -> str:
    """The column of reference `key` (a scenario signal): ``ref_<key>_<unit>``."""
    unit = REF_UNITS.get(key)
    return f"ref_{key}_{unit}" if unit else f"ref_{key}"


@dataclass
class FlightLog:
    """Samples of one flight; arrays have one row per sample."""

    time_s: np.ndarray
    states: np.ndarray
    commands: np.ndarray
    surfaces: np.ndarray
    air: np.ndarray
    wind: np.ndarray | None = None
    references: dict[str, np.ndarray] = field(default_factory=dict)
    meta: dict = field(default_factory=dict)

    def signal(self, name: str) -> np.ndarray:
        """One logged signal by its column name (:attr:`columns`: ``theta_rad``,
        ``cmd_elevator_delta_rad``, ``ref_theta_rad``, ...) or its short name (a state
        ``theta``, ``cmd_elevator``, ``pos_elevator``, ``ref_theta``)."""
        name = _ALIASES.get(name, name)
        if name == TIME_COLUMN:
            return self.time_s
        for cols, arr in ((STATE_COLUMNS, self.states), (CMD_COLUMNS, self.commands),
                          (POS_COLUMNS, self.surfaces), (AIR_NAMES, self.air),
                          (WIND_NAMES if self.wind is not None else (), self.wind)):
            if name in cols:
                return arr[:, cols.index(name)]
        for k, v in self.references.items():
            if name in (ref_column(k), f"ref_{k}"):
                return v
        raise KeyError(f"unknown signal {name!r}; valid: {', '.join(self.columns[1:])}")

    @property
    def columns(self) -> list[str]:
        """The CSV header: every name carries its unit (``_m``, ``_mps``, ``_rad``,
        ``_radps``, ``_n``, ``_rpm``, ``_frac`` for the throttle fraction)."""
        return ([TIME_COLUMN, *STATE_COLUMNS, *CMD_COLUMNS, *POS_COLUMNS, *AIR_NAMES,
                 *(WIND_NAMES if self.wind is not None else ()),
                 *(ref_column(k) for k in self.references)])

    def to_csv(self, path: Path | str) -> Path:
        """Write the log as CSV (header: :attr:`columns`, units in the names)."""
        parts = [self.time_s, self.states, self.commands, self.surfaces, self.air]
        if self.wind is not None:
            parts.append(self.wind)
        parts += list(self.references.values())
        data = np.column_stack(parts)

        def write(fh) -> None:
            w = csv.writer(fh)
            w.writerow(self.columns)
            for row in data:
                w.writerow([f"{v:.10g}" for v in row])
        return atomic_write(path, write)

    def plot(self, path: Path | str, title: str = "", fmt: str | None = None,
             **figure: Any) -> Path:
        """The flight's figure (:func:`jsbcub.plots.flight_figure`: tracked signals against
        their references with requirements and metrics when given in `figure`, theta, q,
        airspeed, altitude, ..., the wind), saved as `fmt` (png, svg, pdf; default the
        suffix of `path`)."""
        from .plots import plot_flight
        return plot_flight(self, path, title, fmt, **figure)

    @property
    def units(self) -> dict[str, str]:
        """The unit of every column (:attr:`columns`), read from its suffix: ``theta_rad``
        rad, ``q_radps`` rad/s, ``airspeed_mps`` m/s, ``thrust_n`` N, ``propeller_rpm`` rpm,
        ``t_s`` s, a throttle fraction ``-`` ('' for a reference of no known unit)."""
        return {c: _UNITS.get(c.rsplit("_", 1)[-1], "") for c in self.columns}

    def to_timeresponse(self) -> Any:
        """The log as python-control's ``TimeResponseData``: the outputs are every logged
        signal (:attr:`columns` after the time, in that order, their names the
        ``output_labels``), the states the 12 states (``state_labels`` the state columns),
        the inputs the pilot commands (``input_labels`` the ``cmd_*`` columns); SI, rad."""
        import control as ct
        names = self.columns[1:]
        return ct.TimeResponseData(
            self.time_s, np.array([self.signal(c) for c in names]), states=self.states.T,
            inputs=self.commands.T, output_labels=names, state_labels=list(STATE_COLUMNS),
            input_labels=list(CMD_COLUMNS), title=str(self.meta.get("title", "flight")))

    def to_dataframe(self) -> Any:
        """The log as a pandas ``DataFrame``, one column per :attr:`columns` (``t_s``
        first, as in the CSV), the units in ``df.attrs["units"]``. pandas is not a
        dependency of jsbcub: ImportError naming it if it is not installed."""
        try:
            import pandas as pd
        except ImportError:
            raise ImportError("FlightLog.to_dataframe needs pandas, which jsbcub does not "
                              "install: pip install pandas (or use to_csv or "
                              "to_timeresponse)") from None
        df = pd.DataFrame({c: self.signal(c) for c in self.columns})
        df.attrs["units"] = self.units
        return df


def _log_row(sim: Any) -> Callable[[], list[float]]:
    """A log row of a plant without Simulator.log_reader, through its public methods."""
    def read() -> list[float]:
        ad = sim.air_data()
        return [sim.time_s, *sim.inputs(), *sim.surfaces(), ad["airspeed_mps"],
                ad["alpha_rad"], ad["beta_rad"], ad["altitude_m"], sim.rpm,
                sim["propulsion/engine/thrust-lbs"] * 4.4482216152605, *sim.wind_ned(),
                *sim.gust_rates()]
    return read


class FlightRecorder:
    """The :mod:`jsbcub.kernel` logger of a :class:`FlightLog`: every column, a row every
    `every` steps (row 0 the initial state), time from the simulator's clock. The logged
    references are the loop set's ``last_refs`` (with the inner loops' own); in open loop
    with references, those at t = 0."""

    phase = "after"

    def __init__(self, every: int = 1) -> None:
        if isinstance(every, bool) or not isinstance(every, numbers.Integral) or every < 1:
            raise ValueError(f"log_every = {every!r}; valid: an integer >= 1")
        self.every = int(every)

    def start(self, flight: Any) -> Callable[[int, np.ndarray, Any], None]:
        sim, loops, references = flight.plant, flight.loops, flight.references
        rows = flight.steps // self.every + 1
        self.t0 = sim.time_s
        self.xs = xs = np.empty((rows, 12))
        # time, commands, surfaces, air data and wind of a row: one read of the simulator
        # (Simulator.log_reader: the numbers of time_s, inputs(), surfaces(), air_data(),
        # rpm, the thrust, wind_ned() and gust_rates()) into one block, split in finish
        n_air, n_wind = len(AIR_NAMES), len(WIND_NAMES)
        self.block = block = np.empty((rows, 9 + n_air + n_wind))
        read = sim.log_reader() if hasattr(sim, "log_reader") else _log_row(sim)
        self.refs_rows = refs_rows = []
        refs0 = dict(references(0.0)) if references is not None else None

        def record(i: int, x: np.ndarray, refs: Any = None) -> None:
            refs = loops.last_refs if loops is not None and i > 0 else refs0
            block[i] = read()
            xs[i] = x
            refs_rows.append(dict(refs) if refs else None)
        record(0, flight.x0)
        return record

    def _references(self) -> dict[str, list[float]]:
        """The logged references as columns, NaN where a row lacks a signal."""
        rows = self.refs_rows
        keys: dict[str, None] = {}          # every signal, in the order it first appears
        for refs in rows:
            if refs:
                for k in refs:
                    keys.setdefault(k, None)
        nan = math.nan
        return {k: [float(refs[k]) if refs and k in refs else nan for refs in rows]
                for k in keys}

    def finish(self, rows: int) -> FlightLog:
        k = rows
        b = self.block[:k]
        n_air = len(AIR_NAMES)
        self.t = b[:, 0].copy()
        self.cm, self.sf = b[:, 1:5].copy(), b[:, 5:9].copy()
        self.air, self.wind = b[:, 9:9 + n_air].copy(), b[:, 9 + n_air:].copy()
        self.refs_log = self._references()
        return FlightLog(time_s=self.t[:k] - self.t0, states=self.xs[:k],
                         commands=self.cm[:k], surfaces=self.sf[:k], air=self.air[:k],
                         wind=self.wind[:k],
                         references={kk: np.asarray(v[:k]) for kk, v in
                                     self.refs_log.items()})


def fly(sim: Simulator, duration_s: float,
        command: Callable[[float, np.ndarray], Sequence[float]] | None = None,
        log_every: int = 1, environment: Any = None, autopilot: Any = None,
        references: Callable[[float], Mapping[str, float]] | None = None) -> FlightLog:
    """Integrate `sim` for `duration_s` from its current state (one
    :func:`jsbcub.kernel.run_flight` with a :class:`FlightRecorder`).

    command(t, x): pilot commands [throttle, elevator, aileron, rudder] added to the trim
    (default: hands off). autopilot + references(t): closed loop instead, the autopilot's
    surface deltas are the commands. environment: `reset(sim)` at the start and
    `apply(sim, t)` before every step. Raises SimulationDiverged at the first non-finite
    state, naming the time and the states."""
    if command is not None and autopilot is not None:
        raise ValueError("give either an open-loop command or an autopilot, not both")
    if autopilot is not None and references is None:
        raise ValueError("an autopilot needs references(t)")
    if not (isinstance(duration_s, int | float) and math.isfinite(duration_s)
            and 0 <= duration_s <= MAX_DURATION_S):      # the log is allocated up front
        from .errors import InputError
        raise InputError(f"duration_s = {duration_s!r}; valid: 0..{MAX_DURATION_S:g} s")
    from .kernel import run_flight
    return run_flight(sim, int(round(duration_s / sim.dt)), loops=autopilot,
                      references=references, inputs=command, environment=environment,
                      logger=FlightRecorder(log_every)).log
