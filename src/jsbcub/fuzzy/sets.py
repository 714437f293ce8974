"""Membership functions and the variables of the fuzzy PID's FIS (see :mod:`jsbcub.fuzzy`).

:class:`FuzzySet` is one linguistic term, a named ``trimf``, ``zmf`` or ``smf`` with the
MATLAB / scikit-fuzzy formula; :class:`FuzzyVariable` an input or output: its universe, the
samples skfuzzy holds it at, its sets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["MF_SHAPES", "MATLAB_OUTPUT_SAMPLES", "FuzzySet", "FuzzyVariable", "FuzzyGains"]

MATLAB_OUTPUT_SAMPLES = 101          # evalfis's default NumSamplePoints
MF_SHAPES = {"trimf": 3, "zmf": 2, "smf": 2}   # shape -> number of parameters

FloatArray = NDArray[np.float64]
_CHUNK = 4096         # samples per block, to bound the memory of huge batches


class FuzzyGains(NamedTuple):
    """The three FIS outputs: floats for scalar inputs, arrays of the broadcast shape otherwise."""

    kp: Any
    ki: Any
    kd: Any


@dataclass(frozen=True)
class FuzzySet:
    """One linguistic term: a named membership function with its parameters."""

    name: str
    shape: str
    params: tuple[float, ...]

    def __post_init__(self) -> None:
        where = f"set {self.name!r}"
        if self.shape not in MF_SHAPES:
            raise ValueError(f"{where}: unknown shape {self.shape!r} (known: "
                             f"{', '.join(MF_SHAPES)})")
        if len(self.params) != MF_SHAPES[self.shape]:
            raise ValueError(f"{where}: {self.shape} takes {MF_SHAPES[self.shape]} parameters, "
                             f"got {len(self.params)}")
        p = self.params
        if any(not math.isfinite(v) for v in p):
            raise ValueError(f"{where}: parameters must be finite, got {list(p)}")
        if self.shape == "trimf" and not (p[0] <= p[1] <= p[2] and p[0] < p[2]):
            raise ValueError(f"{where}: trimf needs a <= b <= c and a < c, got {list(p)}")
        if self.shape in ("zmf", "smf") and not p[0] < p[1]:
            raise ValueError(f"{where}: {self.shape} needs a < b, got {list(p)}")

    def __call__(self, x: ArrayLike) -> FloatArray:
        """Membership of `x`, evaluated analytically (any shape)."""
        x = np.asarray(x, dtype=np.float64)
        p = self.params
        if self.shape == "trimf":
            a, b, c = p
            y = np.zeros_like(x)
            if a != b:
                y = np.where((a < x) & (x < b), (x - a) / (b - a), y)
            if b != c:
                y = np.where((b < x) & (x < c), (c - x) / (c - b), y)
            return np.where(x == b, 1.0, y)
        a, b = p
        m = (a + b) / 2.0
        lo = 2.0 * ((x - a) / (b - a)) ** 2          # rising half of an S, from a
        hi = 2.0 * ((x - b) / (b - a)) ** 2          # the same near b
        if self.shape == "zmf":
            return np.where(x <= a, 1.0, np.where(x < m, 1.0 - lo, np.where(x <= b, hi, 0.0)))
        return np.where(x <= a, 0.0, np.where(x < m, lo, np.where(x <= b, 1.0 - hi, 1.0)))

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Where the MF's formula changes (its support is open between these)."""
        return self.params


@dataclass(frozen=True)
class FuzzyVariable:
    """An input or output of the FIS: a universe [lo, hi] sampled at `samples` points, and sets."""

    name: str
    lo: float
    hi: float
    samples: int
    sets: tuple[FuzzySet, ...]
    description: str = ""

    @property
    def set_names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.sets)

    def index(self, set_name: str) -> int:
        if set_name not in self.set_names:
            raise ValueError(f"{self.name} has no set {set_name!r} (sets: "
                             f"{', '.join(self.set_names)})")
        return self.set_names.index(set_name)

    @cached_property
    def universe(self) -> FloatArray:
        """The sampled universe, as skfuzzy's Antecedent / Consequent would hold it."""
        u = np.linspace(self.lo, self.hi, self.samples)
        u.flags.writeable = False
        return u

    @cached_property
    def sampled(self) -> FloatArray:
        """(sets, samples): each MF sampled on :attr:`universe`."""
        m = np.stack([s(self.universe) for s in self.sets])
        m.flags.writeable = False
        return m

    def membership(self, x: ArrayLike, analytic: bool = False) -> FloatArray:
        """(sets, *shape of x): memberships of `x` clipped to the universe."""
        x = np.clip(np.asarray(x, dtype=np.float64), self.lo, self.hi)
        if analytic:
            return np.stack([s(x) for s in self.sets])
        u = self.universe
        return np.stack([np.interp(x, u, m, left=0.0, right=0.0) for m in self.sampled])
