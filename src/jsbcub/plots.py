"""Figures of flights and linear models (matplotlib, Agg backend, PNG files)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .io import atomic_write  # noqa: E402

if TYPE_CHECKING:
    from .flight import FlightLog

__all__ = ["plot_flight", "save_figure"]


def save_figure(fig: plt.Figure, path: Path | str) -> Path:
    """Save a figure atomically as PNG and close it."""
    out = atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=110), binary=True)
    plt.close(fig)
    return out


def plot_flight(log: FlightLog, path: Path | str, title: str = "") -> Path:
    """3x3 overview: airspeed, altitude, alpha/beta, u/w, q/theta, p/r/phi, psi, surfaces,
    throttle/rpm."""
    t = log.time_s
    deg = 180.0 / math.pi
    fig, ax = plt.subplots(3, 3, figsize=(13, 9), sharex=True)
    panels = [
        (("airspeed_mps", 1, "V [m/s]"),),
        (("altitude_m", 1, "h [m]"),),
        (("alpha_rad", deg, "alpha [deg]"), ("beta_rad", deg, "beta [deg]")),
        (("u_mps", 1, "u [m/s]"), ("w_mps", 1, "w [m/s]")),
        (("theta_rad", deg, "theta [deg]"), ("q_radps", deg, "q [deg/s]")),
        (("phi_rad", deg, "phi [deg]"), ("p_radps", deg, "p [deg/s]"),
         ("r_radps", deg, "r [deg/s]")),
        (("psi_rad", deg, "psi [deg]"),),
        (("pos_elevator_rad", deg, "elevator [deg]"), ("pos_aileron_rad", deg,
                                                       "aileron [deg]"),
         ("pos_rudder_rad", deg, "rudder [deg]")),
        (("pos_throttle_frac", 1, "throttle [-]"),),
    ]
    for a, panel in zip(ax.flat, panels, strict=True):
        for name, k, label in panel:
            a.plot(t, log.signal(name) * k, label=label)
        a.legend(fontsize=8, loc="best")
        a.grid(True, alpha=0.3)
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path)


_UNITS = {"u": ("m/s", 1.0), "w": ("m/s", 1.0), "v": ("m/s", 1.0), "hdot": ("m/s", 1.0),
          "q": ("deg/s", 180 / math.pi), "p": ("deg/s", 180 / math.pi),
          "r": ("deg/s", 180 / math.pi), "theta": ("deg", 180 / math.pi),
          "phi": ("deg", 180 / math.pi), "beta": ("deg", 180 / math.pi)}


def plot_doublets(cases: list, surface: str, path: Path | str) -> Path:
    """Thesis Figs 4.12-4.35 arrangement: one row per state, nonlinear (left) and linear
    (right) side by side, the three amplitudes on one axis, deviations from trim."""
    cs = [c for c in cases if c.surface == surface]
    sig = cs[0].signals
    fig, ax = plt.subplots(len(sig), 2, figsize=(11, 2.4 * len(sig)), sharex=True)
    for i, s in enumerate(sig):
        unit, k = _UNITS[s]
        for c in cs:
            lab = f"+/-{c.amplitude_deg:g} deg"
            ax[i, 0].plot(c.time_s, c.nonlinear[:, i] * k, label=lab)
            ax[i, 1].plot(c.time_s, c.linear[:, i] * k, label=lab)
        lo = min(a.get_ylim()[0] for a in ax[i])
        hi = max(a.get_ylim()[1] for a in ax[i])
        for j, a in enumerate(ax[i]):
            a.set_ylim(lo, hi)
            a.grid(True, alpha=0.3)
            a.set_ylabel(f"d{s} [{unit}]")
            if i == 0:
                a.set_title(f"{surface} doublet, {'nonlinear (JSBSim)' if j == 0 else 'linear'}")
    ax[0, 0].legend(fontsize=8)
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_response_pair(pair, path: Path | str) -> Path:
    """A linear response beside the nonlinear one of the same initial condition/input."""
    sig = pair.signals
    fig, ax = plt.subplots(len(sig), 2, figsize=(11, 2.2 * len(sig) + 0.6), sharex=True,
                           squeeze=False)
    for i, s in enumerate(sig):
        unit, k = _UNITS[s]
        ax[i, 0].plot(pair.time_s, pair.nonlinear[:, i] * k, color="C0")
        ax[i, 1].plot(pair.time_s, pair.linear[:, i] * k, color="C1")
        lo = min(a.get_ylim()[0] for a in ax[i])
        hi = max(a.get_ylim()[1] for a in ax[i])
        for a in ax[i]:
            a.set_ylim(lo, hi)
            a.grid(True, alpha=0.3)
            a.set_ylabel(f"d{s} [{unit}]")
    ax[0, 0].set_title("nonlinear (JSBSim)")
    ax[0, 1].set_title("linear")
    for a in ax[-1]:
        a.set_xlabel("time [s]")
    fig.suptitle(pair.name)
    fig.tight_layout()
    return save_figure(fig, path)
