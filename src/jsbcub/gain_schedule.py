"""Gain-scheduled loops: a gain table over (airspeed, altitude) and the pitch PID and
airspeed PI that look their gains up in it every step (the run-time half of
:mod:`jsbcub.schedule`, which designs the table on the linear models).

The table is controllers/pitch_schedule.json; scenarios name these loops
``pitch_attitude_scheduled`` and ``airspeed_hold_scheduled`` (:mod:`jsbcub.loops`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .autopilot import AirspeedHold, Measurement, PitchAttitude

__all__ = ["GainTable", "ScheduledPitchAttitude", "ScheduledAirspeedHold"]


class GainTable:
    """Gains on a rectangular (airspeed, altitude) grid; bilinear interpolation, clamped."""

    def __init__(self, airspeeds: Sequence[float], altitudes: Sequence[float],
                 gains: dict[str, np.ndarray]) -> None:
        self.v = np.asarray(airspeeds, float)
        self.h = np.asarray(altitudes, float)
        if np.any(np.diff(self.v) <= 0) or np.any(np.diff(self.h) <= 0):
            raise ValueError("gain table axes must be strictly increasing")
        self.g = {k: np.asarray(a, float) for k, a in gains.items()}
        for k, a in self.g.items():
            if a.shape != (len(self.v), len(self.h)) or not np.all(np.isfinite(a)):
                raise ValueError(f"gain table {k!r}: shape {a.shape} (want "
                                 f"{(len(self.v), len(self.h))}) or non-finite entries")

    @classmethod
    def from_points(cls, points: list[dict], key: str = "gains") -> GainTable:
        v = sorted({p["airspeed_mps"] for p in points})
        h = sorted({p["altitude_m"] for p in points})
        bad = [p for p in points if not p["ok"]]
        if bad:
            raise ValueError(f"{len(bad)} grid points have no design (first: "
                             f"{bad[0]['airspeed_mps']} m/s, {bad[0]['altitude_m']} m: "
                             f"{bad[0]['reason']})")
        names = list(points[0][key])
        g = {k: np.empty((len(v), len(h))) for k in names}
        for p in points:
            i, j = v.index(p["airspeed_mps"]), h.index(p["altitude_m"])
            for k in names:
                g[k][i, j] = p[key][k]
        return cls(v, h, g)

    def _locate(self, x: float, ax: np.ndarray) -> tuple[int, float]:
        x = min(max(x, ax[0]), ax[-1])
        i = int(min(np.searchsorted(ax, x, side="right") - 1, len(ax) - 2))
        return i, (x - ax[i]) / (ax[i + 1] - ax[i])

    def __call__(self, airspeed: float, altitude: float) -> dict[str, float]:
        i, a = self._locate(airspeed, self.v)
        j, b = self._locate(altitude, self.h)
        out = {}
        for k, G in self.g.items():
            out[k] = float((1 - a) * (1 - b) * G[i, j] + a * (1 - b) * G[i + 1, j] +
                           (1 - a) * b * G[i, j + 1] + a * b * G[i + 1, j + 1])
        return out


class ScheduledAirspeedHold(AirspeedHold):
    """The throttle PI of the airspeed hold with gains looked up from the measured airspeed
    and altitude every step."""

    name = "airspeed_hold_scheduled"

    def __init__(self, table: GainTable, trim_airspeed: float) -> None:
        g = table(trim_airspeed, 150.0)
        super().__init__(g["kp"], g["ki"], trim_airspeed=trim_airspeed)
        self.table = table

    def step(self, m: Measurement, refs, cmd, dt):
        g = self.table(m.airspeed, m.h)
        self.pid.kp, self.pid.ki = g["kp"], g["ki"]
        super().step(m, refs, cmd, dt)


class ScheduledPitchAttitude(PitchAttitude):
    """The pitch-attitude PID with gains looked up from the measured airspeed and altitude
    every step (the integrator state carries over; the gains vary slowly along a flight)."""

    name = "pitch_attitude_scheduled"

    def __init__(self, table: GainTable) -> None:
        g = table(15.0, 150.0)
        super().__init__(g["kp"], g["ki"], g["kd"])
        self.table = table

    def step(self, m: Measurement, refs, cmd, dt):
        g = self.table(m.airspeed, m.h)
        self.pid.kp, self.pid.ki, self.pid.kd, self.pid.b = g["kp"], g["ki"], g["kd"], g["b"]
        super().step(m, refs, cmd, dt)
