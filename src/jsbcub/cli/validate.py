"""`jsbcub validate GROUP`: the open-loop validation figure groups (thesis sec. 4.3,
Appendix B, Fig. 4.3)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .args import add_trim_point, command_provenance, int_at_least, subcommand

__all__ = ["cmd_validate", "add_parsers"]


def cmd_validate(args: argparse.Namespace) -> int:
    """Open-loop validation figure groups (thesis sec. 4.3, Appendix B, Fig. 4.3), written
    to exactly --out (default out/validate/GROUP)."""
    from .. import reports
    from ..io import check_out_dir
    out = check_out_dir(args.out if args.out is not None else Path("out/validate") / args.group)
    prov = command_provenance(args)
    if args.group == "doublets":
        summary = reports.validate_doublets(out, args.airspeed, args.altitude, provenance=prov)
    elif args.group == "modal":
        summary = reports.validate_modal(out, args.airspeed, args.altitude, provenance=prov)
    else:
        summary = reports.validate_envelope(out, workers=args.workers,
                                            progress=not args.json, provenance=prov)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    if args.group == "doublets":
        print(f"{'surface':<10}{'amp deg':>8}  " + "  ".join(f"{'state':>6}{'nrmse':>8}"
                                                      for _ in range(4)))
        rows = summary["cases"]
        for i in range(0, len(rows), 4):
            grp = rows[i:i + 4]
            print(f"{grp[0]['surface']:<10}{grp[0]['amplitude_deg']:>8g}  " + "  ".join(
                f"{r['state']:>6}{(r['nrmse'] or float('nan')):>8.4f}" for r in grp))
    elif args.group == "modal":
        for r in summary["responses"]:
            print(f"{r['response']:<44}{r['signal']:>6}  nrmse {r['nrmse']:.4f}")
    else:
        bad = [p for p in summary["points"] if not p["ok"]]
        pv = summary["provenance"]
        print(f"{len(summary['points'])} points in {pv['wall_s']:.1f} s on "
              f"{pv['workers']} workers; {len(bad)} did not trim")
        for p in bad:
            print(f"  {p['airspeed_mps']:g} m/s, {p['altitude_m']:g} m: {p['reason']}")
    print(f"wrote in {out}: " + ", ".join(summary.get("figures", summary.get("files", [])))
          + ", summary.json, provenance.json")
    return 0


def add_parsers(sub: Any) -> None:
    """Register `validate` on the jsbcub subcommand parser."""
    sp = subcommand(sub, "validate", "linear vs nonlinear doublets, modal and impulse responses, "
                    "envelope sweep",
                    "GROUP doublets: thesis Figs 4.11-4.35; modal: Appendix B; envelope: Fig. 4.3 "
                    "(trim and modes over 12-25 m/s x 0-1000 m). PNGs, summary.json and "
                    "provenance.json go into exactly --out.")
    sp.add_argument("group", choices=("doublets", "modal", "envelope"), metavar="GROUP",
                    help="doublets, modal or envelope")
    add_trim_point(sp, json_help="print the summary JSON (with provenance) instead of the table")
    sp.add_argument("--out", default=None,
                    help="output folder, exactly (default out/validate/GROUP)")
    sp.add_argument("--workers", type=int_at_least(1, 64, "processes"), default=2,
                    help="processes for the envelope sweep (default 2)")
    sp.set_defaults(func=cmd_validate)
