"""`jsbcub tune LOOP ...` and `jsbcub compare LOOP ...` (thesis chapter 6)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .tuning import AXES, CONTROLLER_KINDS, TUNED_DIR

__all__ = ["add_tuning_parsers", "cmd_tune", "cmd_compare"]


def _bounds_arg(v: list[str] | None) -> str | tuple[float, ...] | None:
    if not v:
        return None
    if len(v) == 1 and v[0] in ("thesis", "loop"):
        return v[0]
    try:
        return tuple(float(x) for x in v)
    except ValueError:
        raise ValueError(f"--bounds {' '.join(v)}: give thesis, loop, LOW HIGH or six "
                         f"numbers (LOW HIGH for Kp, Ki, Kd)") from None


def cmd_tune(args: argparse.Namespace) -> int:
    """GA tuning of one loop on JSBSim; prints the tuned gains and their verification."""
    from .tuning import run_tuning
    run_dir = args.resume or args.run_dir
    try:
        rec = run_tuning(args.loop, args.controller, pop=args.pop, gens=args.gens,
                         seed=args.seed, objective=args.objective,
                         bounds=_bounds_arg(args.bounds),
                         operators=args.operators, workers=args.workers,
                         scheduler=args.scheduler, backend="dask" if args.dask else None,
                         run_dir=run_dir, resume=args.resume is not None,
                         out_dir=args.out_dir, progress=not args.quiet,
                         stop_after=args.stop_after,
                         scheduler_timeout_s=args.scheduler_timeout,
                         tune_scaling=args.tune_scaling)
    except (ConnectionError, TimeoutError) as e:
        print(f"jsbcub: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(rec, indent=2))
        return 0
    c = rec["controller"]
    print(f"{args.loop} {args.controller}: Kp {c['kp']:.6g}  Ki {c['ki']:.6g}  Kd {c['kd']:.6g}"
          f"  best {rec['provenance']['objective']} {rec['best_cost']:.6g} after "
          f"{rec['evaluations']} evaluations (generation {rec['generation']})")
    v = rec.get("verified_nonlinear")
    if v:
        print("  verified on JSBSim: " + "  ".join(
            f"{k} {val:.4g}" for k, val in v.items() if isinstance(val, float)))
        name = f"{args.loop}_{args.controller.replace('-', '_')}.json"
        print(f"  wrote {Path(args.out_dir) / name}")
    else:
        print(f"  stopped early; continue with --resume {rec['provenance']['run_dir']}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    """All controllers of one loop on JSBSim, beside the thesis's Table 6."""
    from .compare import compare_loop, comparison_table
    from .io import write_json
    extra = []
    for name in args.anfis or ():
        from .anfis.control import build_anfis_loop
        from .tuning import _flight
        extra.append((f"anfis_{name}", build_anfis_loop(name, _flight(15.0, 150.0,
                                                                      "classical").trim)))
    res = compare_loop(args.loop, args.turbulence, extra, tuned_dir=args.tuned_dir)
    if args.out:
        write_json(args.out, res)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(comparison_table(res))
    return 0


def add_tuning_parsers(sub: argparse._SubParsersAction) -> None:
    """Register `tune` and `compare` on the jsbcub subcommand parser."""
    sp = sub.add_parser("tune", help="GA-tune a loop's PID or fuzzy PID on JSBSim")
    sp.add_argument("loop", choices=tuple(AXES))
    sp.add_argument("--controller", choices=CONTROLLER_KINDS, default="pid")
    sp.add_argument("--pop", type=int, default=80, help="population (thesis 80)")
    sp.add_argument("--gens", type=int, default=220, help="generations (thesis 220)")
    sp.add_argument("--seed", type=int, default=0)
    sp.add_argument("--objective", default="itae",
                    help="itae (default), iae, ise, mse_overshoot")
    sp.add_argument("--bounds", nargs="+", metavar="B",
                    help="search bounds: loop (default, scaled per loop), thesis "
                         "([-100, 100], initial [0, 40]), LOW HIGH, or six numbers")
    sp.add_argument("--operators", default="gaot",
                    help="mutations: gaot (GAOT's defaults, default) or thesis (unifMutation 8)")
    sp.add_argument("--tune-scaling", action="store_true",
                    help="fuzzy-pid: tune K1, K2 too (5 genes; default: the thesis's 3 genes "
                         "Kp, Ki, Kd with K1, K2 hand-set)")
    sp.add_argument("--workers", type=int, default=2, help="worker processes")
    sp.add_argument("--scheduler", help="Dask scheduler address tcp://HOST:PORT")
    sp.add_argument("--scheduler-timeout", type=float, default=10.0,
                    help="seconds to wait for the Dask scheduler and its workers")
    sp.add_argument("--dask", action="store_true", help="a local Dask cluster of --workers")
    sp.add_argument("--run-dir", help="checkpoint folder (default runs/tune/LOOP_KIND_seedS)")
    sp.add_argument("--resume", metavar="DIR", help="continue the run checkpointed in DIR")
    sp.add_argument("--stop-after", type=int, help="stop after this generation (resumable)")
    sp.add_argument("--out-dir", default=str(TUNED_DIR), help="where the tuned JSON goes")
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    sp.set_defaults(func=cmd_tune)
    sp = sub.add_parser("compare", help="fuzzy PID + GA, fuzzy PID, GA PID and classic PID "
                        "on one loop, beside the thesis")
    sp.add_argument("loop", choices=tuple(AXES))
    sp.add_argument("--json", action="store_true")
    sp.add_argument("--turbulence", type=int, metavar="SEED",
                    help="fly through seeded moderate Dryden turbulence")
    sp.add_argument("--anfis", nargs="*", metavar="NAME", help="add trained ANFIS models")
    sp.add_argument("--tuned-dir", default=str(TUNED_DIR))
    sp.add_argument("--out", help="also write the comparison JSON here")
    sp.set_defaults(func=cmd_compare)
