"""Discrete linear filters from continuous transfer functions (lead/lag, washout, servos).

A proper continuous transfer function num(s)/den(s) is realised in state space and
discretised with the bilinear (Tustin) rule at the step of the first update (re-discretised
if the step changes). `update(reference, measurement, dt)` filters reference - measurement;
`filter(x, dt)` filters a signal directly. Output saturated to [lo, hi].
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import numpy as np
from scipy.signal import cont2discrete, tf2ss

from .base import saturate

__all__ = ["LTIFilter", "lead_lag", "washout", "first_order_lag"]


@functools.lru_cache(maxsize=256)
def _tustin(num: tuple[str, ...], den: tuple[str, ...], dt: str
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """(Ad, Bd[:, 0], Cd[0], Dd) of num/den at step dt (the floats as float.hex, so that
    -0.0 and 0.0 stay apart), read-only: every GA evaluation builds its loops anew, the
    same filters, now discretised once per process."""
    A, B, C, D = tf2ss(np.array([float.fromhex(v) for v in num]),
                       np.array([float.fromhex(v) for v in den]))
    Ad, Bd, Cd, Dd, _ = cont2discrete((A, B, C, D), float.fromhex(dt), method="bilinear")
    out = (Ad, Bd[:, 0], Cd[0], float(Dd[0, 0]))
    for a in out[:3]:
        a.flags.writeable = False
    return out


class LTIFilter:
    """num(s)/den(s), Tustin-discretised; coefficients in descending powers of s."""

    def __init__(self, num: Sequence[float], den: Sequence[float], lo: float = -math.inf,
                 hi: float = math.inf, name: str = "") -> None:
        num = np.atleast_1d(np.asarray(num, dtype=float))
        den = np.atleast_1d(np.asarray(den, dtype=float))
        if den.size == 0 or den[0] == 0:
            raise ValueError(f"{name or 'filter'}: leading denominator coefficient is zero")
        if num.size > den.size:
            raise ValueError(f"{name or 'filter'}: improper transfer function")
        if lo > hi:
            raise ValueError(f"saturation lo = {lo} > hi = {hi}")
        self.num, self.den, self.lo, self.hi, self.name = num, den, lo, hi, name
        self._dt = None
        self.reset()

    def _discretise(self, dt: float) -> None:
        self._m = _tustin(tuple(v.hex() for v in self.num.tolist()),
                          tuple(v.hex() for v in self.den.tolist()), float(dt).hex())
        Ad, Bd, Cd, Dd = self._m
        n = Ad.shape[0]
        if self._x.shape != (n,):
            self._x = np.zeros(n)
            self._s = 0.0
        # a first-order filter runs in scalar arithmetic, its state in self._s: the same
        # IEEE products and sums as the 1x1 matrix products (c x + d u; a x + b u) without
        # numpy's call overhead (a yaw damper's washout runs at every step of every flight)
        self._scalar = (float(Ad[0, 0]), float(Bd[0]), float(Cd[0]), Dd) if n == 1 else None
        self._dt = dt

    def reset(self) -> None:
        n = max(len(self.den) - 1, 0)
        self._x = np.zeros(n)
        self._s = 0.0

    def filter(self, x: float, dt: float) -> float:
        if dt != self._dt:
            self._discretise(dt)
        sc = self._scalar
        if sc is not None:                        # first order (the reference below)
            a, b, c, d = sc
            s = self._s
            y = c * s + d * x
            self._s = a * s + b * x
            lo, hi = self.lo, self.hi
            return lo if y < lo else hi if y > hi else y
        Ad, Bd, Cd, Dd = self._m
        y = float(Cd @ self._x) + Dd * x if self._x.size else Dd * x
        if self._x.size:
            self._x = Ad @ self._x + Bd * x
        return saturate(y, self.lo, self.hi)

    def update(self, reference: float, measurement: float, dt: float) -> float:
        return self.filter(reference - measurement, dt)

    def dc_gain(self) -> float:
        return float(self.num[-1] / self.den[-1]) if self.den[-1] != 0 else math.inf


def lead_lag(k: float, zero: float, pole: float, **kw: float) -> LTIFilter:
    """k (s + zero) / (s + pole): a lead when pole > zero, a lag when pole < zero (rad/s)."""
    return LTIFilter([k, k * zero], [1.0, pole], name="lead_lag", **kw)


def washout(k: float, cutoff: float, **kw: float) -> LTIFilter:
    """k s / (s + cutoff): passes oscillations above the cutoff, blocks steady turns."""
    if cutoff <= 0:
        raise ValueError(f"washout cutoff = {cutoff} must be positive (rad/s)")
    return LTIFilter([k, 0.0], [1.0, cutoff], name="washout", **kw)


def first_order_lag(k: float, tau: float, **kw: float) -> LTIFilter:
    """k / (tau s + 1)."""
    if tau <= 0:
        raise ValueError(f"time constant tau = {tau} must be positive (s)")
    return LTIFilter([k], [tau, 1.0], name="lag", **kw)
