"""Fuzzy-PID controller (thesis Fig. 6.11): a Mamdani FIS adjusts the PID gains online.

Each step the error e and its rate de/dt are scaled by K1 and K2 into the FIS universe
[-1, 1] (clipped); the FIS (controllers/fuzzy_pid_rules.json through its lookup surface,
:mod:`jsbcub.fuzzy`) returns normalised adjustments a_p, a_i, a_d in [-0.71, 0.71] and the
gains become

    Kp = Kp0 (1 + c_p a_p),  Ki = Ki0 (1 + c_i a_i),  Kd = Kd0 (1 + c_d a_d),

around the base gains Kp0, Ki0, Kd0 (c_* = adjustment authority, 0.5 by default). The
control law, derivative filter, saturation and anti-windup are those of :class:`PID`.
The thesis forms de(k) = e(k) - e(k-1) per sample; here de is the rate (e(k) - e(k-1))/dt
so that K2 does not depend on the step (thesis K2 = our K2 / dt).
Same interface as every controller: update(reference, measurement, dt), reset().
"""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import lru_cache

from .pid import PID

__all__ = ["FuzzyPID"]


@lru_cache(maxsize=4)
def _surface(rules: str):
    from ..fuzzy import FuzzyPIDRules
    return FuzzyPIDRules.load(rules).lookup_surface()


class FuzzyPID:
    """PID whose gains a fuzzy inference system adjusts from (e, de/dt) every step."""

    def __init__(self, kp: float, ki: float, kd: float, k1: float, k2: float,
                 authority: tuple[float, float, float] = (0.5, 0.5, 0.5),
                 rules: str = "fuzzy_pid_rules", n: float = 40.0, lo: float = -math.inf,
                 hi: float = math.inf, derivative_on: str = "measurement",
                 b: float = 1.0) -> None:
        if k1 <= 0 or k2 <= 0:
            raise ValueError(f"scaling gains must be positive, got K1 = {k1}, K2 = {k2}")
        if len(authority) != 3 or any(not 0 <= c < 1.4 for c in authority):
            raise ValueError(f"authority must be three numbers in [0, 1.4) (the FIS output "
                             f"reaches +/-0.71, so 1.4 would zero a gain), got {authority}")
        self.kp0, self.ki0, self.kd0 = float(kp), float(ki), float(kd)
        self.k1, self.k2 = float(k1), float(k2)
        self.authority = tuple(float(c) for c in authority)
        self.surface = _surface(rules)
        self.pid = PID(kp, ki, kd, n=n, lo=lo, hi=hi, derivative_on=derivative_on, b=b)
        self.reset()

    def reset(self) -> None:
        self.pid.reset()
        self._e_prev: float | None = None
        self.gains = (self.kp0, self.ki0, self.kd0)

    def update(self, reference: float, measurement: float, dt: float) -> float:
        e = reference - measurement
        e_prev = self._e_prev
        de = 0.0 if e_prev is None else (e - e_prev) / dt
        self._e_prev = e
        # min(1, max(-1, .)) as comparisons, the same choices (NaN -> -1 included)
        en = self.k1 * e
        en = en if en > -1.0 else -1.0
        en = en if en < 1.0 else 1.0
        den = self.k2 * de
        den = den if den > -1.0 else -1.0
        den = den if den < 1.0 else 1.0
        if isinstance(en, float) and isinstance(den, float):
            ap, ai, ad = self.surface.evaluate_floats(en, den)
        else:
            ap, ai, ad = self.surface.evaluate(en, den)
        cp, ci, cd = self.authority
        p = self.pid
        p.kp = kp = self.kp0 * (1.0 + cp * ap)
        p.ki = ki = self.ki0 * (1.0 + ci * ai)
        p.kd = kd = self.kd0 * (1.0 + cd * ad)
        self.gains = (kp, ki, kd)
        return p.update(reference, measurement, dt)

    def stepper(self) -> Callable[[float, float, float], float]:
        """:meth:`update` as one closure, for a loop that calls it at every step (the
        native pitch bench, :mod:`jsbcub.native`): the surface's evaluator and the PID's
        arithmetic inlined, its state in the closure, the same operations in the same order
        (tests/test_fast_loop.py holds it to update bit for bit). It starts from this
        controller's state now and does not write its state back: :meth:`reset` and
        :meth:`update` are unaffected. A PID without back-calculation anti-windup gets
        :meth:`update` itself."""
        p = self.pid
        if p.windup != "back-calculation":
            return self.update
        ev = self.surface.evaluator()
        k1, k2 = self.k1, self.k2
        kp0, ki0, kd0 = self.kp0, self.ki0, self.kd0
        cp, ci, cd = self.authority
        n, b, lo, hi, tt = p.n, p.b, p.lo, p.hi, p.tt
        on_error = p.derivative_on == "error"
        e_prev, prev, d, integral = self._e_prev, p._prev, p.d_state, p.integral

        def update(reference: float, measurement: float, dt: float) -> float:
            nonlocal e_prev, prev, d, integral
            e = reference - measurement
            de = 0.0 if e_prev is None else (e - e_prev) / dt
            e_prev = e
            en = k1 * e
            en = en if en > -1.0 else -1.0
            en = en if en < 1.0 else 1.0
            den = k2 * de
            den = den if den > -1.0 else -1.0
            den = den if den < 1.0 else 1.0
            ap, ai, ad = ev(en, den)
            kp = kp0 * (1.0 + cp * ap)
            ki = ki0 * (1.0 + ci * ai)
            kd = kd0 * (1.0 + cd * ad)
            # PID.update with these gains
            sig = e if on_error else -measurement
            if prev is None:
                prev = sig
            d = (d + n * (sig - prev)) / (1.0 + n * dt)
            prev = sig
            v = kp * (b * reference - measurement) + ki * integral + kd * d
            u = lo if v < lo else hi if v > hi else v
            if ki != 0.0:
                integral += dt * (e + (u - v) / (ki * tt))
            return u
        return update
