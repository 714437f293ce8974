"""Design the pitch-attitude PID and the airspeed PI at every envelope grid point (in
processes) and write the gain schedule to controllers/pitch_schedule.json with provenance.

Usage: python scripts/design_schedule.py [--workers 2] [--out FILE | --install]
(default out: runs/design/pitch_schedule.json; --install replaces
controllers/pitch_schedule.json)
"""

from __future__ import annotations

import sys
import time
from concurrent.futures import ProcessPoolExecutor

from jsbcub.envelope import DEFAULT_AIRSPEEDS, DEFAULT_ALTITUDES
from jsbcub.io import write_json
from jsbcub.provenance import provenance
from jsbcub.schedule import (
    GainTable,
    design_schedule_point,
    reference_airspeed_step,
    reference_step,
)
from jsbcub.scriptargs import artifact_path, script_parser

ARTIFACT = "controllers/pitch_schedule.json"


def main() -> None:
    ap = script_parser(__doc__, artifact=ARTIFACT,
                       default_out="runs/design/pitch_schedule.json")
    ap.add_argument("--workers", type=int, default=2, choices=range(1, 65), metavar="N",
                    help="processes (default 2); the result does not depend on it")
    a = ap.parse_args()
    out = artifact_path(a, ARTIFACT)
    grid = [(v, h) for v in DEFAULT_AIRSPEEDS for h in DEFAULT_ALTITUDES]
    t0 = time.perf_counter()
    refs = {}
    for key, (t, y, g) in (("pitch", reference_step()), ("airspeed", reference_airspeed_step())):
        refs[key] = (t.tolist(), y.tolist(), g)
    with ProcessPoolExecutor(max_workers=a.workers) as ex:
        points = []
        vs, hs = zip(*grid, strict=True)
        for i, p in enumerate(ex.map(design_schedule_point, vs, hs, [refs] * len(grid)), 1):
            points.append(p)
            sys.stderr.write(f"\rschedule {i}/{len(grid)} {time.perf_counter() - t0:6.1f} s")
    sys.stderr.write("\n")
    GainTable.from_points(points)            # validates the grid is complete
    write_json(out, {"provenance": provenance(extra={
                                      "made_by": "scripts/design_schedule.py",
                                      "requirement": "same handling everywhere: at each "
                                      "point one loop-gain factor of the pitch PID makes the "
                                      "linear 0.087 rad pitch step follow the classical pitch "
                                      "PID's at 15 m/s, 150 m, and one factor of the throttle "
                                      "PI makes the 1 m/s airspeed step (altitude hold on) "
                                      "follow the classical airspeed PI's there: minimum RMS "
                                      "difference",
                                      "reference_gains": refs["pitch"][2],
                                      "reference_airspeed_gains": refs["airspeed"][2],
                                      "wall_s": time.perf_counter() - t0}),
                     "points": points})
    print(f"wrote {out} ({len(points)} points in {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
