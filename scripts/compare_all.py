"""The chapter-6 comparison tables for all three loops, calm air and seeded moderate
turbulence, with the ANFIS controllers (thesis ch. 7) where they apply: writes
controllers/tuned/comparison.json and comparison.md (text tables, thesis beside ours).

ANFIS rows: pitch -> the longitudinal `pitch` model; roll -> the lateral variants 1
(`lateral_bank_sideslip`) and 3 (`lateral_roll_sideslip`), which drive aileron and rudder
(the yaw damper of the roll test is theirs then); variant 2 (`lateral_yaw_rudder`) learns
the sideslip/yaw-rate rudder loop, not a heading loop, so the yaw table has none.

Usage: python scripts/compare_all.py [--turbulence-seed 11] [--out controllers/tuned]
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jsbcub.anfis.control import build_anfis_loop
from jsbcub.compare import compare_loop, comparison_table
from jsbcub.io import write_json, write_text
from jsbcub.tuning import _flight

ANFIS_ROWS = {"pitch": ("pitch",), "roll": ("lateral_bank_sideslip", "lateral_roll_sideslip"),
              "yaw": ()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--turbulence-seed", type=int, default=11)
    ap.add_argument("--out", default="controllers/tuned")
    a = ap.parse_args()
    trim = _flight(15.0, 150.0, "classical").trim
    results, text = [], []
    for loop, names in ANFIS_ROWS.items():
        for seed in (None, a.turbulence_seed):
            extra = [(f"anfis_{n}", build_anfis_loop(n, trim)) for n in names]
            res = compare_loop(loop, seed, extra)
            results.append(res)
            text.append(comparison_table(res))
            print(text[-1], flush=True)
    out = Path(a.out)
    write_json(out / "comparison.json", {"tables": results})
    write_text(out / "comparison.md", "# Chapter-6 comparison on JSBSim\n\nMade by "
               "`python scripts/compare_all.py`; step 0.087 rad (metrics over 4 s), doublet "
               "+/-5 deg (RMS and ITAE of the tracking error over 6 s); thesis Table 6 "
               "beside.\n\n```\n" + "\n\n".join(text) + "\n```\n")


if __name__ == "__main__":
    main()
