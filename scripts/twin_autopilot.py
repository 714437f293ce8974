"""The chapter-5 autopilot on the geometry twin, as designed for j3cub and adapted to the twin
(issue 14 item 4: "the autopilots are adapted so every scenario meets its requirement on the
geometry twin too, or the note says which cannot and why").

For each chapter-5 scenario (the scenarios of jsbcub.montecarlo.DEFAULT_REQUIREMENTS, judged
on those requirements: the requirement texts of controllers/classical.json), the nominal
calm-air flight (``jsbcub montecarlo SCENARIO --samples 1 --uncertainty none``: sample 0 with
nothing drawn) on

* ``j3cub`` with the gain set ``classical`` (the reference: the design's own aircraft),
* ``j3cub_geometry`` with ``classical`` (j3cub's autopilot flown unchanged on the twin),
* ``j3cub_geometry`` with ``classical_j3cub_geometry`` (the same design rules applied to the
  twin's linear model by ``scripts/design_classical.py --aircraft j3cub_geometry``),

and writes ``DIR/twin_autopilot.json`` (atomically, with provenance): per scenario and flight
each requirement's metric, bound and whether it is met, and the summary lists ``meets``
(scenarios meeting every requirement) and ``misses`` (with the missed requirements) per
flight.

Usage: python scripts/twin_autopilot.py [--out DIR]   (default out: runs/twin_autopilot)
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from jsbcub.errors import InputError

TWIN = "j3cub_geometry"
FLIGHTS = (("j3cub", "classical"), (TWIN, "classical"), (TWIN, "classical_j3cub_geometry"))
"""(aircraft, gain set) of each flight."""


def flight_key(aircraft: str, gains: str) -> str:
    return f"{aircraft}/{gains}"


def _value(rec: Mapping[str, Any], metric: str) -> float | None:
    from jsbcub.montecarlo import _lookup
    v = _lookup(rec, metric)
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else None


def fly_nominal(scenario: str, aircraft: str, gains: str) -> dict[str, Any]:
    """The nominal calm-air flight of `scenario` on `aircraft` with gain set `gains`: each
    requirement's metric value, bound and whether it is met."""
    from jsbcub.montecarlo import requirement_bound, run_montecarlo
    mc = run_montecarlo(scenario, 1, 0, uncertainty="none", aircraft=aircraft,
                        backend="serial", gains=gains)
    rec = mc.samples[0]
    reqs = [{"name": r["name"], "metric": r["metric"], "bound": requirement_bound(r),
             "value": _value(rec, r["metric"]), "met": bool(rec["requirements"][r["name"]])}
            for r in mc.requirements]
    return {"diverged": bool(rec.get("diverged")), "failed": rec.get("failed"),
            "requirements": reqs, "all_requirements": all(r["met"] for r in reqs)}


def twin_autopilot(scenarios: Sequence[str] | None = None) -> dict[str, Any]:
    from jsbcub.montecarlo import DEFAULT_REQUIREMENTS
    names = tuple(scenarios or DEFAULT_REQUIREMENTS)
    bad = [n for n in names if n not in DEFAULT_REQUIREMENTS]
    if bad:
        raise InputError(f"--scenarios: {', '.join(bad)}: not a chapter-5 scenario; valid: "
                         f"{', '.join(DEFAULT_REQUIREMENTS)}")
    out: dict[str, Any] = {"flights": [flight_key(a, g) for a, g in FLIGHTS],
                           "scenarios": {}}
    for n in names:
        out["scenarios"][n] = {flight_key(a, g): fly_nominal(n, a, g) for a, g in FLIGHTS}
    summary: dict[str, Any] = {}
    for a, g in FLIGHTS:
        k = flight_key(a, g)
        cells = {n: out["scenarios"][n][k] for n in names}
        summary[k] = {"meets": [n for n, c in cells.items() if c["all_requirements"]],
                      "misses": {n: [r for r in c["requirements"] if not r["met"]]
                                 for n, c in cells.items() if not c["all_requirements"]}}
    out["summary"] = summary
    return out


def main(argv: Sequence[str] | None = None) -> int:
    from jsbcub.io import check_out_dir, output_set, write_json
    from jsbcub.provenance import provenance
    from jsbcub.scriptargs import script_parser
    ap = script_parser(__doc__, default_out="runs/twin_autopilot")
    ap.add_argument("--scenarios", default="", help="comma-separated (default: all nine)")
    a = ap.parse_args(argv)
    try:
        out = check_out_dir(a.out)
        data = twin_autopilot(tuple(x for x in a.scenarios.split(",") if x))
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    data["provenance"] = provenance(command=["twin_autopilot.py", *(argv or sys.argv[1:])],
                                    extra={"made_by": "scripts/twin_autopilot.py"})
    with output_set(out) as stage:
        write_json(stage / "twin_autopilot.json", data)
    for k, s in data["summary"].items():
        miss = "; ".join(f"{n} ({', '.join(r['name'] for r in rs)})"
                         for n, rs in s["misses"].items())
        print(f"{k:<40} meets {len(s['meets'])}/{len(data['scenarios'])}; misses: "
              f"{miss or 'none'}")
    print(f"wrote {Path(out) / 'twin_autopilot.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
