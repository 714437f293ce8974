"""`jsbcub runway`: the aircraft at rest on a runway (default KSFO 28R, FlightGear's default
airport), flown hands off with brakes on, optionally streamed live to FlightGear about that
runway point (:mod:`jsbcub.runway`)."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from .args import add_aircraft, aircraft_of, command_provenance, finite, subcommand
from .replay import add_flightgear, check_flightgear

__all__ = ["cmd_runway", "add_parsers", "RUNWAY_WATCH"]

RUNWAY_WATCH = ("fgfs --native-fdm=socket,in,60,,5550,udp --fdm=null --airport=KSFO "
                "--runway=28R")
"""The FlightGear command line that shows the default runway stream (port 5550)."""


def cmd_runway(args: argparse.Namespace) -> int:
    """Rest the aircraft on the runway; flight.csv, metrics.json, provenance.json in exactly
    --out (default runs/runway)."""
    from ..io import check_out_dir, output_set, write_json
    from ..provenance import write_provenance
    from ..runway import check_runway, rest_on_runway
    aircraft = aircraft_of(args)
    check_runway(args.latitude, args.longitude, args.heading, args.elevation, args.throttle,
                 args.duration)
    check_flightgear(args)              # --realtime, --rate: only with --flightgear
    out = Path(args.out)
    check_out_dir(out)
    origin = [args.latitude, args.longitude]
    prov = command_provenance(args, extra={"origin_deg": origin,
                                           "ground_m": args.elevation})
    live = None
    if args.flightgear is not None:
        from ..flightgear import LiveStream
        live = LiveStream(args.flightgear, realtime=args.realtime, rate_hz=args.fg_rate,
                          origin_deg=(args.latitude, args.longitude), ground_m=args.elevation)
    try:
        rest = rest_on_runway(args.latitude, args.longitude, args.heading, args.elevation,
                              args.throttle, args.duration, aircraft=aircraft,
                              environment=live.wrap(None) if live is not None else None)
    finally:
        if live is not None:
            live.sender.close()
    m = rest.metrics | {"aircraft": aircraft, "duration_s": args.duration}
    with output_set(out) as stage:
        rest.log.to_csv(stage / "flight.csv")
        write_json(stage / "metrics.json", m | {"provenance": prov})
        write_provenance(stage, prov)
    if live is not None:
        host, port = args.flightgear
        print(f"streamed {live.sender.sent} packets to {host}:{port} (FGNetFDM v24, "
              f"{args.fg_rate:g} Hz, realtime x{args.realtime:g}) about "
              f"{args.latitude:.6f}, {args.longitude:.6f}", file=sys.stderr)
    if args.json:
        print(json.dumps(m | {"provenance": prov}, indent=2))
        return 0
    print(f"runway at latitude {args.latitude:.6f}, longitude {args.longitude:.6f} deg, "
          f"heading {args.heading:.2f} deg, ground {args.elevation:.3f} m: "
          f"{'at rest on all wheels' if m['all_wheels_on_ground'] else 'NOT on all wheels'}")
    for name, w in m["wheels"].items():
        print(f"  {name:<11} wow {w['wow']:.0f}  compression {w['compression_m'] * 1e3:.2f} mm")
    print(f"  v_down {m['v_down_mps'] * 1e3:.3f} mm/s  pitch "
          f"{math.degrees(m['theta_rad']):.3f} deg (three-point "
          f"{math.degrees(m['three_point_attitude_rad']):.3f})  CG {m['cg_height_m']:.3f} m "
          f"above ground  {m['distance_from_point_m'] * 1e3:.2f} mm from the point")
    print(f"wrote {out}/flight.csv, metrics.json, provenance.json")
    return 0


def add_parsers(sub: Any) -> None:
    """Register `runway` on the jsbcub subcommand parser."""
    from ..runway import KSFO_28R, KSFO_28R_HEADING_DEG, KSFO_ELEVATION_M
    sp = subcommand(
        sub, "runway", "the aircraft at rest on a runway (default KSFO 28R), FlightGear view",
        "Puts the aircraft on the runway at the geodetic point (its CG over it) and true "
        "heading given, at its three-point attitude just above its wheels, engine running "
        "at --throttle (0: idle), brakes on, and flies it hands off for --duration s; writes "
        "flight.csv (the columns of jsbcub fly: jsbcub replay RUN_DIR replays it about this "
        "runway) and metrics.json (each wheel's weight-on-wheels and compression, vertical "
        "speed, pitch against the three-point attitude) into exactly --out. The default is "
        "FlightGear's default start, KSFO runway 28R (OurAirports' runway end; "
        "jsbcub.runway). JSBSim's terrain is at --elevation: give the height of "
        "FlightGear's scenery there (/position/ground-elev-m) so that its runway and ours "
        f"agree. With --flightgear, watch with `{RUNWAY_WATCH}`.")
    sp.add_argument("--latitude", type=finite("latitude, deg"), default=KSFO_28R[0],
                    metavar="DEG", help=f"geodetic latitude of the point, deg, -90..90 "
                    f"(default {KSFO_28R[0]}: KSFO 28R)")
    sp.add_argument("--longitude", type=finite("longitude, deg"), default=KSFO_28R[1],
                    metavar="DEG", help=f"longitude, deg east, -180..180 (default "
                    f"{KSFO_28R[1]})")
    sp.add_argument("--heading", type=finite("heading, deg"), default=KSFO_28R_HEADING_DEG,
                    metavar="DEG", help=f"true heading of the nose, deg (default "
                    f"{KSFO_28R_HEADING_DEG:.2f}: runway 28R, the bearing of its 10L end)")
    sp.add_argument("--elevation", type=finite("elevation, m"), default=KSFO_ELEVATION_M,
                    metavar="M", help=f"ground (JSBSim terrain) elevation above sea level, m "
                    f"(default {KSFO_ELEVATION_M:.4f}: KSFO's 13 ft); match FlightGear's "
                    f"scenery height there")
    sp.add_argument("--throttle", type=finite("throttle fraction"), default=0.0,
                    metavar="F", help="throttle 0..1 (default 0: idle; the engine runs)")
    sp.add_argument("--duration", type=finite("duration, s"), default=10.0, metavar="S",
                    help="flight time, s (default 10; 0.1..600)")
    sp.add_argument("--out", default="runs/runway",
                    help="output folder, exactly (default runs/runway)")
    sp.add_argument("--json", action="store_true",
                    help="print the metrics (with provenance) as one JSON object")
    add_aircraft(sp)
    add_flightgear(sp, always=False)
    sp.set_defaults(func=cmd_runway)
