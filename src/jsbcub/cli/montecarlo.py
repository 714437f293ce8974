"""`jsbcub montecarlo TARGET --samples N --seed S`: a scenario, or a comparison loop's
controllers on the same samples, flown over turbulence seeds and parameter uncertainty
(jsbcub.montecarlo)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .args import command_provenance, int_at_least, seed, subcommand

__all__ = ["cmd_montecarlo", "add_parsers"]


def _controllers(text: str) -> list[str]:
    names = [c.strip() for c in text.split(",")]
    if not text.strip() or any(not c for c in names):
        raise argparse.ArgumentTypeError(f"{text!r}: give controller labels separated by "
                                         f"commas, e.g. classic_pid,fuzzy_pid_ga")
    return names


def cmd_montecarlo(args: argparse.Namespace) -> int:
    """Run the Monte Carlo; print its summary (or, with --json, one JSON object). With
    ``--aircraft both`` it runs once per aircraft on the same samples' seeds, into
    ``--out``/<aircraft>, and the JSON holds one summary per aircraft under ``aircraft``."""
    from ..io import check_out_dir
    from ..resources import aircraft_names, check_aircraft
    both = args.aircraft == "both"
    if args.aircraft is not None and not both:
        check_aircraft(args.aircraft)
    out = None
    if args.out is None:
        if args.resume:
            raise ValueError("--resume needs --out DIR (the folder holding the checkpoint)")
    elif args.out:
        out = check_out_dir(Path(args.out))
    prov = command_provenance(args, seeds={"montecarlo": args.seed})
    if not both:
        js = _run(args, args.aircraft, out, prov)
        if args.json:
            print(json.dumps(js | {"provenance": prov}, indent=2))
        return 0
    runs = {ac: _run(args, ac, None if out is None else check_out_dir(out / ac), prov)
            for ac in aircraft_names()}
    if args.json:
        print(json.dumps({"aircraft": runs, "provenance": prov}, indent=2))
    return 0


def _run(args: argparse.Namespace, aircraft: str | None, out: Path | None,
         prov: dict[str, Any]) -> dict[str, Any]:
    """One aircraft's run: its --json summary (printed as a table unless --json)."""
    from ..montecarlo import progress_to_stderr, run_montecarlo
    backend = "dask" if (args.dask or args.scheduler) else (
        "serial" if args.workers == 0 else "process")
    mc = run_montecarlo(args.target, args.samples, args.seed, uncertainty=args.uncertainty,
                        aircraft=aircraft, controllers=args.controllers or (),
                        gains=args.gains,
                        backend=backend, workers=args.workers or None,
                        scheduler=args.scheduler, out=out, resume=args.resume,
                        progress=None if args.json else progress_to_stderr,
                        worst=args.worst, provenance=prov)
    js = mc.json_summary()
    if args.json:
        return js
    s = mc.summary
    print(f"{mc.run['target']}: {s['samples']} samples (seed {args.seed}, uncertainty "
          f"{args.uncertainty}, aircraft {mc.run['aircraft']}), {s['diverged']} diverged"
          + (f", {s['trim_failed']} failed to trim" if s.get("trim_failed") else ""))
    for name, r in s["requirements"].items():
        print(f"  {name:<34} p_meet {r['p_meet']:.3f}  95 % [{r['ci95'][0]:.3f}, "
              f"{r['ci95'][1]:.3f}]  ({r['met']}/{s['samples']}, Wilson)")
    for p in s.get("paired", []):
        ci = p["ci95"]
        print(f"  paired {p['metric']}: {p['a']} - {p['b']} mean "
              + ("-" if p["mean_diff"] is None else f"{p['mean_diff']:.4g} 95 % "
                 f"[{ci[0]:.4g}, {ci[1]:.4g}] (bootstrap, n {p['n']})"))
    if out is not None:
        print(f"wrote {out}/samples.json, summary.json, metrics.png, provenance.json"
              + (", worst/*.toml" if s.get("worst") and "controllers" not in s else ""))
    return js


def add_parsers(sub: Any) -> None:
    """Register `montecarlo` on the jsbcub subcommand parser."""
    sp = subcommand(
        sub, "montecarlo", "fly a scenario or a comparison loop over turbulence and "
        "parameter uncertainty",
        "Sample i is drawn from numpy SeedSequence([SEED, i]): a turbulence seed (moderate "
        "Dryden) and the parameters (mass +/-5 %, CG +/-2 cm, servo bandwidth +/-20 %, every "
        "run-time coefficient uniform in its documented range). Same seed, same results on "
        "every backend. Prints per requirement the fraction of samples meeting it with a "
        "Wilson 95 % interval; writes samples.json, summary.json, metrics.png, the worst "
        "samples as replayable scenario files (worst/*.toml) and a checkpoint into "
        "exactly --out. A comparison loop (compare:pitch|roll|yaw) flies each controller of "
        "--controllers on the same samples, with paired bootstrap comparisons.")
    sp.add_argument("target", help="a scenario TOML file or bundled name (e.g. pitch_step), "
                    "or compare:pitch|roll|yaw for a chapter-6 comparison loop")
    sp.add_argument("--samples", type=int_at_least(1, 1_000_000, "samples"), required=True,
                    help="number of samples N (>= 1)")
    sp.add_argument("--seed", type=seed, required=True, help="seed S of the run")
    sp.add_argument("--aircraft", default=None, metavar="NAME",
                    help="aircraft flown (default: the scenario's own, else j3cub), or "
                         "'both': every aircraft under aircraft/ in turn, into --out/NAME; the "
                         "coefficient ranges drawn from are its coefficients.toml's")
    sp.add_argument("--gains", default=None, metavar="SET",
                    help="a scenario's gain set flown instead of its own: classical, thesis "
                         "or classical_j3cub_geometry (the classical design made on the "
                         "geometry twin)")
    sp.add_argument("--uncertainty", choices=("none", "turbulence", "params", "all"),
                    default="all", help="what varies between samples (default all)")
    sp.add_argument("--controllers", type=_controllers, default=None,
                    help="comparison loops: labels flown, comma-separated (default every "
                         "available: fuzzy_pid_ga,fuzzy_pid,ga_pid,classic_pid,"
                         "thesis_classic_pid); the first is compared with each other one")
    sp.add_argument("--workers", type=int_at_least(0, 1024, "workers"), default=None,
                    help="worker processes (default the CPU count; 0: in this process)")
    sp.add_argument("--dask", action="store_true",
                    help="evaluate on Dask (a local cluster of --workers processes)")
    sp.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                    help="a running Dask scheduler (implies --dask)")
    sp.add_argument("--out", default=None,
                    help="output folder, exactly (default: none; needed for --resume)")
    sp.add_argument("--resume", action="store_true",
                    help="continue the checkpoint in --out (the same options required)")
    sp.add_argument("--worst", type=int_at_least(0, 100, "worst"), default=3,
                    help="worst samples saved as scenario files (default 3)")
    sp.add_argument("--json", action="store_true",
                    help="print one JSON object (samples, diverged, requirements with "
                         "p_meet and ci95, ...); no progress lines")
    sp.set_defaults(func=cmd_montecarlo)
