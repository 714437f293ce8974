"""Design our classic single-loop PIDs of the roll (phi -> aileron) and yaw (psi -> rudder)
loops of the chapter-6 comparison on the linear model, and write controllers/axis_classic.json
with the requirement and the achieved response beside each gain (the pitch PID is
controllers/classical.json's, from scripts/design_classical.py).

Usage: python scripts/design_axis_pid.py [--out FILE | --install]
(default out: runs/design/axis_classic.json; --install replaces controllers/axis_classic.json)
"""

from __future__ import annotations

import time

from jsbcub.axes import design_axis_pid, evaluate_controller
from jsbcub.io import write_json
from jsbcub.provenance import provenance
from jsbcub.scriptargs import artifact_path, script_parser

ARTIFACT = "controllers/axis_classic.json"


def main() -> None:
    ap = script_parser(__doc__, artifact=ARTIFACT, default_out="runs/design/axis_classic.json")
    a = ap.parse_args()
    out = artifact_path(a, ARTIFACT)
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
    write_json(out, {"provenance": provenance(extra={
                         "made_by": "scripts/design_axis_pid.py",
                         "sign": "airframe sign: surface = +PID(error); stabilising "
                                 "gains are negative (jsbcub.axes)",
                         "wall_s": time.perf_counter() - t0}),
                     "loops": loops})
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
