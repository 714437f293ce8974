"""Classical design tools on python-control: root-locus gains (the rlocfind equivalent),
the gain for a damping ratio, damp tables, margins (the root-locus figure with design
lines: :func:`jsbcub.plots.plot_root_locus`).

Conventions: SISO open loops L(s) = C(s) G(s) in negative feedback, 1 + K L(s) = 0 for
K >= 0 (pass -L to design a loop whose plant gain is negative, e.g. pitch attitude with
positive elevator pitching nose-down). All frequencies rad/s.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
from scipy.optimize import brentq

__all__ = ["closed_loop_poles", "rlocfind", "gain_for_damping", "damp_table", "margins",
           "siso"]


def siso(sys: ct.StateSpace, output: str, input_: str) -> ct.TransferFunction:
    """The transfer function from a named input to a named state/output."""
    outs, ins = list(sys.output_labels), list(sys.input_labels)
    if output not in outs or input_ not in ins:
        raise KeyError(f"no channel {input_!r} -> {output!r}; inputs {ins}, outputs {outs}")
    sub = ct.ss(sys.A, np.asarray(sys.B)[:, [ins.index(input_)]],
                np.asarray(sys.C)[[outs.index(output)], :],
                np.asarray(sys.D)[[outs.index(output)], [ins.index(input_)]])
    return ct.minreal(ct.ss2tf(sub), verbose=False)


def _numden(L: ct.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    num = np.atleast_1d(np.squeeze(np.asarray(L.num[0][0], dtype=float)))
    den = np.atleast_1d(np.squeeze(np.asarray(L.den[0][0], dtype=float)))
    return num, den


def closed_loop_poles(L: ct.TransferFunction, k: float) -> np.ndarray:
    """Roots of den(s) + k num(s)."""
    num, den = _numden(L)
    n = max(len(num), len(den))
    return np.roots(np.pad(den, (n - len(den), 0)) + k * np.pad(num, (n - len(num), 0)))


def rlocfind(L: ct.TransferFunction, s_point: complex) -> tuple[float, np.ndarray]:
    """K = -1 / L(s*) (its real part; the imaginary part measures how far s* is from the
    locus) and the closed-loop poles at that K."""
    val = complex(ct.evalfr(L, complex(s_point)))
    k = -1.0 / val
    return float(k.real), closed_loop_poles(L, float(k.real))


def _dominant_zeta(poles: np.ndarray, wn_min: float) -> float:
    cands = [p for p in poles if abs(p) > wn_min]
    if not cands:
        return 1.0
    return min((-p.real / abs(p) for p in cands), default=1.0)


def gain_for_damping(L: ct.TransferFunction, zeta: float, k_max: float = 1e4,
                     wn_min: float = 0.0, n: int = 2000) -> float:
    """Smallest K >= 0 where the least-damped closed-loop pole (|s| > wn_min) reaches damping
    `zeta` (decreasing or increasing through it), refined by brentq on the locus."""
    ks = np.concatenate([[0.0], np.logspace(-6, math.log10(k_max), n)])
    z = np.array([_dominant_zeta(closed_loop_poles(L, k), wn_min) for k in ks])
    d = z - zeta
    idx = np.flatnonzero(np.sign(d[:-1]) != np.sign(d[1:]))
    if idx.size == 0:
        raise ValueError(f"no gain in [0, {k_max:g}] gives a damping ratio of {zeta}")
    i = idx[0]
    return float(brentq(lambda k: _dominant_zeta(closed_loop_poles(L, k), wn_min) - zeta,
                        ks[i], ks[i + 1]))


def damp_table(sys: ct.LTI) -> list[dict[str, float]]:
    """Poles with natural frequency, damping and time constant (MATLAB damp)."""
    out = []
    for p in np.asarray(ct.poles(sys)):
        wn = abs(p)
        out.append({"pole_re": float(p.real), "pole_im": float(p.imag), "wn_radps": wn,
                    "zeta": float(-p.real / wn) if wn > 0 else math.nan,
                    "time_constant_s": float(-1 / p.real) if p.real != 0 else math.inf})
    return out


def margins(L: ct.LTI) -> dict[str, float]:
    """Gain margin (dB), phase margin (deg) and their crossover frequencies (rad/s)."""
    gm, pm, wg, wp = ct.margin(L)
    return {"gain_margin_db": float(20 * math.log10(gm)) if gm and np.isfinite(gm)
            else math.inf, "phase_margin_deg": float(pm), "w_gain_crossover": float(wp),
            "w_phase_crossover": float(wg)}
