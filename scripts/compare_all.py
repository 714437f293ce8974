"""The chapter-6 comparison tables for all three loops, calm air and seeded moderate
turbulence, with the ANFIS controllers (thesis ch. 7) where they apply: writes
controllers/tuned/comparison.json and comparison.md (text tables, thesis beside ours).

ANFIS rows: pitch -> the longitudinal `pitch` model; roll -> the lateral variants 1
(`lateral_bank_sideslip`) and 3 (`lateral_roll_sideslip`), which drive aileron and rudder
(the yaw damper of the roll test is theirs then); variant 2 (`lateral_yaw_rudder`) learns
the sideslip/yaw-rate rudder loop, not a heading loop, so the yaw table has none.

Usage: python scripts/compare_all.py [--turbulence-seed 11] [--mean-seeds 11 16]
       [--out DIR | --install]
(default out: runs/compare; --install replaces controllers/tuned/comparison.{json,md})
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from jsbcub.anfis.control import build_anfis_loop
from jsbcub.axes import _flight
from jsbcub.compare import compare_loop, comparison_table
from jsbcub.io import output_set, write_json, write_text
from jsbcub.provenance import provenance
from jsbcub.scriptargs import artifact_path, script_parser

ARTIFACT = "controllers/tuned"

ANFIS_ROWS = {"pitch": ("pitch",), "roll": ("lateral_bank_sideslip", "lateral_roll_sideslip"),
              "yaw": ()}


def main() -> None:
    ap = script_parser(__doc__, artifact=ARTIFACT + "/comparison.{json,md}",
                       default_out="runs/compare")
    ap.add_argument("--turbulence-seed", type=int, default=11,
                    help="the seed of the full turbulent table")
    ap.add_argument("--mean-seeds", type=int, nargs=2, default=(11, 16), metavar=("A", "B"),
                    help="mean step ITAE and doublet RMS over seeds A..B-1")
    a = ap.parse_args()
    out = artifact_path(a, ARTIFACT) if a.install else Path(a.out)
    trim = _flight(15.0, 150.0, "classical").trim
    results, text = [], []
    for loop, names in ANFIS_ROWS.items():
        for seed in (None, a.turbulence_seed):
            extra = [(f"anfis_{n}", build_anfis_loop(n, trim)) for n in names]
            res = compare_loop(loop, seed, extra)
            results.append(res)
            text.append(comparison_table(res))
            print(text[-1], flush=True)
        extra = [(f"anfis_{n}", build_anfis_loop(n, trim)) for n in names]
        runs = [compare_loop(loop, k, extra) for k in range(*a.mean_seeds)]
        mean = {"loop": loop, "seeds": list(range(*a.mean_seeds)), "rows": []}
        lines = [f"loop {loop}, mean over moderate-turbulence seeds "
                 f"{a.mean_seeds[0]}-{a.mean_seeds[1] - 1}",
                 f"{'controller':<28}{'step ITAE':>12}{'dbl RMS':>10}{'dbl ITAE':>10}"]
        for i, r0 in enumerate(runs[0]["rows"]):
            vals = {k: float(np.mean([r["rows"][i][k] for r in runs]))
                    for k in ("itae", "doublet_rms", "doublet_itae")}
            mean["rows"].append({"controller": r0["controller"], **vals})
            lines.append(f"{r0['controller']:<28}{vals['itae']:>12.4e}"
                         f"{vals['doublet_rms']:>10.4f}{vals['doublet_itae']:>10.3e}")
        results.append(mean)
        text.append("\n".join(lines))
        print(text[-1], flush=True)
    with output_set(out) as stage:
        write_json(stage / "comparison.json", {"provenance": provenance(
            seeds={"turbulence": a.turbulence_seed, "mean_from": a.mean_seeds[0],
                   "mean_to_excl": a.mean_seeds[1]}), "tables": results})
        write_text(stage / "comparison.md", "# Chapter-6 comparison on JSBSim\n\nMade by "
                   "`python scripts/compare_all.py`; step 0.087 rad (metrics over 4 s), "
                   "doublet +/-5 deg (RMS and ITAE of the tracking error over 6 s); thesis "
                   "Table 6 beside.\n\n```\n" + "\n\n".join(text) + "\n```\n")
    print(f"wrote {out / 'comparison.json'}, {out / 'comparison.md'}")


if __name__ == "__main__":
    main()
