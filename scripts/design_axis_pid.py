"""Design our classic single-loop PIDs of the roll (phi -> aileron) and yaw (psi -> rudder)
loops of the chapter-6 comparison on the linear model, and write controllers/axis_classic.json
with the requirement and the achieved response beside each gain (the pitch PID is
controllers/classical.json's, from scripts/design_classical.py).

Usage: python scripts/design_axis_pid.py [--out controllers/axis_classic.json]
"""

from __future__ import annotations

import argparse
import datetime as dt
import time

from jsbcub import __version__
from jsbcub.io import write_json
from jsbcub.tuning import _git_rev, design_axis_pid, evaluate_controller


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="controllers/axis_classic.json")
    a = ap.parse_args()
    t0 = time.perf_counter()
    loops = {}
    for axis in ("roll", "yaw"):
        spec, info = design_axis_pid(axis)
        loops[axis] = {"gains": {"kp": spec.kp, "ki": spec.ki, "kd": spec.kd, "b": spec.b},
                       **info, "flown_nonlinear": evaluate_controller(axis, spec)}
        g = loops[axis]["gains"]
        print(f"{axis}: Kp {g['kp']:.4g} Ki {g['ki']:.4g} Kd {g['kd']:.4g}; linear "
              f"settling {info['achieved_linear']['settling_time_s']:.3f} s, overshoot "
              f"{info['achieved_linear']['overshoot_pct']:.2f} %")
    write_json(a.out, {"provenance": {"made_by": "scripts/design_axis_pid.py",
                                      "jsbcub": __version__, "git": _git_rev(),
                                      "date": dt.date.today().isoformat(),
                                      "sign": "thesis sign: surface = -PID(error); positive "
                                              "gains are stabilising",
                                      "wall_s": time.perf_counter() - t0},
                       "loops": loops})
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
