"""`jsbcub fly SCENARIO`: fly a scenario TOML and print its tracking metrics."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from .args import add_figure_format, add_turbulence, command_provenance, subcommand
from .replay import add_flightgear, check_flightgear

__all__ = ["cmd_fly", "add_parsers"]


def _default_out(base: str, name: str) -> Path:
    """``base/name`` for a default output folder: `name` (a scenario's) must be one plain
    folder name, so that nothing is written outside `base`."""
    if not name or name in (".", "..") or Path(name).name != name or "\\" in name:
        raise ValueError(f"scenario name {name!r} is not a plain folder name (letters, "
                         f"digits, '_', '-', '.'); give --out DIR")
    return Path(base) / name


def cmd_fly(args: argparse.Namespace) -> int:
    """Fly a scenario TOML: flight.csv, flight.png (or .svg, .pdf: --format),
    metrics.json, provenance.json in exactly --out (default out/fly/SCENARIO_NAME; '' for
    none)."""
    from ..io import check_out_dir
    from ..resources import resolve_scenario
    from ..scenario import load_scenario, run_scenario
    sc = load_scenario(resolve_scenario(args.scenario))     # a bare name: a bundled one
    if args.aircraft is not None:        # --aircraft overrides the scenario's `aircraft`
        import dataclasses

        from .args import aircraft_of
        sc = dataclasses.replace(sc, aircraft=aircraft_of(args))
    if args.gains is not None:           # --gains overrides the scenario's gain set
        import dataclasses
        sc = dataclasses.replace(sc, gains=args.gains)
    if args.out is None:
        out = _default_out("out/fly", sc.name)
    else:
        out = Path(args.out) if args.out else None
    if out is not None:
        check_out_dir(out)
    turb = False if args.turbulence is None else args.turbulence
    seed = sc.seed if turb is True else (None if turb is False else turb)
    src = Path(sc.source) if Path(sc.source).is_file() else None
    prov = command_provenance(args, scenario=src,
                              seeds={"scenario": sc.seed, "turbulence": seed})
    live = None
    check_flightgear(args)              # --realtime, --rate: only with --flightgear
    if args.flightgear is not None:      # FGNetFDM packets while it flies (jsbcub.flightgear)
        from ..flightgear import LiveStream
        live = LiveStream(args.flightgear, realtime=args.realtime, rate_hz=args.fg_rate)
    try:
        res = run_scenario(sc, out, turbulence=turb, provenance=prov,
                           figure_format=args.format, observer=live)
    finally:
        if live is not None:
            live.sender.close()
    if live is not None:
        host, port = args.flightgear
        print(f"streamed {live.sender.sent} packets to {host}:{port} (FGNetFDM v24, "
              f"{args.fg_rate:g} Hz, realtime x{args.realtime:g})", file=sys.stderr)
    if args.json:
        print(json.dumps(res | {"provenance": prov}, indent=2))
        return 0
    print(f"scenario {sc.name}: {'DIVERGED ' + res.get('error', '') if res['diverged'] else 'ok'}")
    for sig, m in res["metrics"].items():
        print(f"  {sig:<10}" + "  ".join(f"{k} {v:.4g}" if v is not None else f"{k} -"
                                        for k, v in m.items()))
    for sig, d in res.get("decay", {}).items():
        print(f"  decay {sig}: " + ", ".join(f"{k} {v:.4g}" for k, v in d.items()
                                             if v is not None))
    if out:
        print(f"wrote {out}/flight.csv, flight.{args.format}, metrics.json, provenance.json")
    return 0


def add_parsers(sub: Any) -> None:
    """Register `fly` on the jsbcub subcommand parser."""
    sp = subcommand(sub, "fly", "fly a scenario TOML (scripts/scenarios/*.toml)",
                    "Trims, flies the scenario's autopilot and commands, prints the tracking "
                    "metrics; writes flight.csv, flight.png (each tracked signal against its "
                    "reference with the requirement bands and metrics; --format svg|pdf), "
                    "metrics.json and provenance.json into exactly --out.")
    sp.add_argument("scenario", help="a scenario TOML file, or the name of a bundled one "
                    "(e.g. pitch_step; see scripts/scenarios/)")
    sp.add_argument("--out", default=None,
                    help="output folder, exactly (default out/fly/SCENARIO_NAME; '' for "
                         "no files)")
    sp.add_argument("--json", action="store_true",
                    help="print the metrics (with provenance) as one JSON object")
    add_turbulence(sp, True, "the scenario's own seed")
    from ..schema import GAIN_SETS
    sp.add_argument("--gains", default=None, choices=GAIN_SETS,
                    help="gain set flown instead of the scenario's [controller] gains: "
                         "classical, thesis or classical_j3cub_geometry (the classical "
                         "design made on the geometry twin)")
    sp.add_argument("--aircraft", default=None, metavar="NAME",
                    help="aircraft under aircraft/ flown instead of the scenario's own "
                         "`aircraft` (default: the scenario's, j3cub if it names none)")
    add_figure_format(sp)
    add_flightgear(sp, always=False)
    sp.set_defaults(func=cmd_fly)
