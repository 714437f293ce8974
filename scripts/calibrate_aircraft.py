"""Calibrate the aerodynamic coefficients so that the linear modes at 15 m/s, 150 m match the
thesis's (docs/thesis.md#modes), each coefficient bounded by its physical range.

Free coefficients: Cmalpha, Cmq (short period), CD0 (phugoid damping), Clp (roll), Cnbeta,
Cnr (Dutch roll), Clbeta (spiral), Cm0 (trim elevator = thesis 0.0164 rad). Cmalphadot
follows Cmq by the downwash ratio of the build-up (Cmalphadot/Cmq = 0.40).
The coefficients are written as JSBSim properties at run time, so one Simulator serves the
whole search; the result is written to coefficients.toml, then j3cub.xml and the README
table are rendered from it (`jsbcub build-aircraft`).

Usage: python scripts/calibrate_aircraft.py [--dry-run]
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from scipy.optimize import least_squares

from jsbcub.airframe import PARAM_PREFIX, load_airframe, update_coefficient_values
from jsbcub.cli.aircraft import cmd_build_aircraft
from jsbcub.cli.model import modes_table
from jsbcub.linearize import linearize
from jsbcub.modes import THESIS_MODES, analyse_modes
from jsbcub.sim import Simulator
from jsbcub.trim import trim

FREE = ("Cmalpha", "Cmq", "CD0", "Clp", "Cnbeta", "Cnr", "Clbeta", "Cm0")
DOWNWASH_RATIO = 0.40
TRIM_ELEVATOR = 0.0164


def targets(ma, tr) -> np.ndarray:
    th = THESIS_MODES
    sp, ph, ro, sl, dr = (ma[m] for m in ("short_period", "phugoid", "roll", "spiral",
                                          "dutch_roll"))
    spiral_rate = sl.eigenvalue.real        # stable spiral: negative
    return np.array([
        (sp.wn_radps / th["short_period"]["wn_radps"] - 1) / 0.05,
        (sp.zeta - th["short_period"]["zeta"]) / 0.04,
        (ph.wn_radps / th["phugoid"]["wn_radps"] - 1) / 0.07,
        (ph.zeta - th["phugoid"]["zeta"]) / 0.015,
        (ro.time_constant_s / th["roll"]["time_constant_s"] - 1) / 0.07,
        (spiral_rate / th["spiral"]["eigenvalue"].real - 1) / 0.15,
        (dr.wn_radps / th["dutch_roll"]["wn_radps"] - 1) / 0.05,
        (dr.zeta - th["dutch_roll"]["zeta"]) / 0.025,
        (tr.elevator_rad - TRIM_ELEVATOR) / 0.002,
    ])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dry-run", action="store_true", help="do not write the result")
    args = ap.parse_args()
    air = load_airframe()
    sim = Simulator()
    c = air.coefficients
    x0 = np.array([c[n].value for n in FREE])
    lo = np.array([c[n].min for n in FREE])
    hi = np.array([c[n].max for n in FREE])
    cmad = c["Cmalphadot"]

    def apply(x: np.ndarray) -> None:
        for n, v in zip(FREE, x, strict=True):
            sim[PARAM_PREFIX + n] = v
        sim[PARAM_PREFIX + "Cmalphadot"] = float(np.clip(DOWNWASH_RATIO * x[1], cmad.min,
                                                         cmad.max))

    def fun(x: np.ndarray) -> np.ndarray:
        apply(x)
        tr = trim(sim, 15.0, 150.0)
        return targets(analyse_modes(linearize(sim, tr)), tr)

    sol = least_squares(fun, np.clip(x0, lo, hi), bounds=(lo, hi), diff_step=1e-3,
                        x_scale=np.abs(x0) + 1e-3, max_nfev=200)
    apply(sol.x)
    tr = trim(sim, 15.0, 150.0)
    ma = analyse_modes(linearize(sim, tr))
    print(modes_table(ma))
    print("scaled residuals:", np.round(sol.fun, 3))
    values = dict(zip(FREE, (float(v) for v in sol.x), strict=True))
    values["Cmalphadot"] = sim[PARAM_PREFIX + "Cmalphadot"]
    for n, v in values.items():
        flag = " (at range limit)" if math.isclose(v, c[n].min) or math.isclose(v, c[n].max) \
            else ""
        print(f"{n:>11}: estimate {c[n].estimate:9.4g} -> {v:9.4g}  range "
              f"[{c[n].min:g}, {c[n].max:g}]{flag}")
    if not args.dry_run:
        update_coefficient_values(values)
        cmd_build_aircraft(argparse.Namespace())


if __name__ == "__main__":
    main()
