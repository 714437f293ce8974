"""`jsbcub tune LOOP ...` and `jsbcub compare LOOP ...` (thesis chapter 6)."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from ..axes import AXES, CONTROLLER_KINDS, TUNED_DIR
from .args import add_figure_format, add_turbulence, command_line, int_at_least, seed

__all__ = ["add_parsers", "cmd_tune", "cmd_compare"]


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


def _default_run_dir(args: argparse.Namespace) -> Path:
    return Path("runs") / "tune" / f"{args.loop}_{args.controller}_seed{args.seed}"


def cmd_tune(args: argparse.Namespace) -> int:
    """GA tuning of one loop on JSBSim; prints the tuned gains and their verification.
    Everything goes into the run folder (--out, or the --resume folder); the committed
    controllers/tuned/ file changes only with --install."""
    from ..tuning import installed_tuned_dir, run_tuning
    if args.resume is not None and args.out is not None and \
            Path(args.out).resolve() != Path(args.resume).resolve():
        raise ValueError(f"--out {args.out} with --resume {args.resume}: a resumed run "
                         f"writes into its own folder; give --resume {args.resume} alone")
    run_dir = Path(args.resume if args.resume is not None else
                   args.out if args.out is not None else _default_run_dir(args))
    from .args import aircraft_of
    aircraft = aircraft_of(args)
    if args.install and aircraft != "j3cub":
        from ..errors import InputError
        raise InputError(f"--install with --aircraft {aircraft}: controllers/tuned/ holds "
                         f"j3cub's tuned controllers; valid: --install only for j3cub")
    try:
        rec = run_tuning(args.loop, args.controller, pop=args.pop, gens=args.gens,
                         seed=args.seed, objective=args.objective,
                         bounds=_bounds_arg(args.bounds),
                         operators=args.operators, workers=args.workers,
                         scheduler=args.scheduler, backend="dask" if args.dask else None,
                         run_dir=run_dir, resume=args.resume is not None,
                         progress=not args.quiet and not args.json,
                         stop_after=args.stop_after,
                         scheduler_timeout_s=args.scheduler_timeout,
                         tune_scaling=args.tune_scaling, install=args.install,
                         command=command_line(args), aircraft=aircraft,
                         robust=args.robust)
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
    name = f"{args.loop}_{args.controller.replace('-', '_')}.json"
    if v:
        print("  verified on JSBSim: " + "  ".join(
            f"{k} {val:.4g}" for k, val in v.items() if isinstance(val, float)))
        print(f"  wrote {run_dir / name}, history.csv, history.png, provenance.json")
        if args.install:
            print(f"  installed {installed_tuned_dir() / name}")
        else:
            print(f"  (controllers/tuned/ unchanged: --install replaces {name} there)")
    else:
        print(f"  stopped early; continue with --resume {run_dir}")
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    """All controllers of one loop on JSBSim, beside the thesis's Table 6."""
    from ..compare import compare_loop, comparison_table
    from ..io import check_out_dir, output_set, write_json
    from ..provenance import provenance, write_provenance
    from .args import aircraft_of
    aircraft = aircraft_of(args)
    out = check_out_dir(args.out) if args.out else None
    extra = []
    for name in args.anfis or ():
        from ..anfis.control import build_anfis_loop
        from ..axes import _flight
        extra.append((f"anfis_{name}", build_anfis_loop(name, _flight(15.0, 150.0,
                                                                      "classical",
                                                                      aircraft).trim)))
    traces: dict[str, dict] | None = {} if out is not None else None
    res = compare_loop(args.loop, args.turbulence, extra, tuned_dir=args.tuned_dir,
                       traces=traces, aircraft=aircraft)
    res["provenance"] = prov = provenance(command=command_line(args),
                                          seeds={"turbulence": args.turbulence})
    fig_name = f"comparison.{args.format}"
    if out is not None:
        from ..axes import get_axis
        from ..plots import plot_comparison
        turb = ("calm air" if args.turbulence is None else
                f"moderate Dryden turbulence, seed {args.turbulence}")
        title = (f"{args.loop} loop: every controller on JSBSim, {aircraft}, 15 m/s, 150 m; "
                 f"{turb}")
        with output_set(out) as stage:
            write_json(stage / "comparison.json", res)
            plot_comparison(traces or {}, get_axis(args.loop).signal, stage / fig_name,
                            title, args.format)
            write_provenance(stage, prov)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(comparison_table(res))
        if out is not None:
            print(f"wrote {out / 'comparison.json'}, {out / fig_name}, "
                  f"{out / 'provenance.json'}")
    return 0


def _positive_float(text: str) -> float:
    import math
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(v) and 0.0 < v <= 3600.0):
        raise argparse.ArgumentTypeError(f"{text}: give seconds > 0 and <= 3600")
    return v


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Register `tune` and `compare` on the jsbcub subcommand parser."""
    from .args import add_aircraft
    sp = sub.add_parser(
        "tune", help="GA-tune a loop's PID or fuzzy PID on JSBSim",
        description="GA-tune a loop's PID or fuzzy PID on JSBSim (thesis ch. 6): the 0.087 "
                    "rad attitude step at 15 m/s, 150 m, cost by --objective. Checkpoints "
                    "every generation; writes history.csv, history.png, provenance.json and, "
                    "when complete, LOOP_KIND.json into the run folder (--out). The committed "
                    "controllers/tuned/LOOP_KIND.json is replaced only with --install.")
    sp.add_argument("loop", choices=tuple(AXES), help="the loop: " + ", ".join(AXES))
    sp.add_argument("--controller", choices=CONTROLLER_KINDS, default="pid",
                    help="pid (default) or fuzzy-pid")
    sp.add_argument("--pop", type=int, default=80, help="population (thesis 80)")
    sp.add_argument("--gens", type=int, default=220, help="generations (thesis 220)")
    sp.add_argument("--seed", type=seed, default=0, help="GA seed (default 0)")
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
    sp.add_argument("--robust", type=int_at_least(0, 100, "seed count"), default=0,
                    metavar="K",
                    help="the robust objective: the mean cost over calm air and K moderate "
                         "Dryden seeds derived from --seed (jsbcub.tuning.robust_seeds); "
                         "each evaluation K + 1 flights (default 0: calm air)")
    sp.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    sp.add_argument("--scheduler", help="Dask scheduler address tcp://HOST:PORT")
    sp.add_argument("--scheduler-timeout", type=_positive_float, default=10.0,
                    help="seconds to wait for the Dask scheduler and its workers (default 10)")
    sp.add_argument("--dask", action="store_true", help="a local Dask cluster of --workers")
    sp.add_argument("--out", metavar="DIR", default=None,
                    help="run folder, exactly: checkpoint, history, tuned JSON, provenance "
                         "(default runs/tune/LOOP_KIND_seedSEED)")
    sp.add_argument("--resume", metavar="DIR",
                    help="continue the run checkpointed in DIR (its files stay in DIR)")
    sp.add_argument("--stop-after", type=int_at_least(0, None, "generation"),
                    help="stop after this generation (resumable)")
    sp.add_argument("--install", action="store_true",
                    help="when complete, also replace the committed "
                         "controllers/tuned/LOOP_KIND.json")
    sp.add_argument("--json", action="store_true",
                    help="print the tuned record (gains, cost, verification, provenance) as "
                         "JSON")
    sp.add_argument("--quiet", action="store_true", help="no progress bar")
    add_aircraft(sp)
    sp.set_defaults(func=cmd_tune)
    sp = sub.add_parser(
        "compare", help="fuzzy PID + GA, fuzzy PID, GA PID and classic PID on one loop, "
                        "beside the thesis",
        description="Fly every controller of one loop on JSBSim (0.087 rad step and +/-5 deg "
                    "doublet at 15 m/s, 150 m) beside the thesis's Table 6: the GA-tuned "
                    "fuzzy PID and PID (from --tuned-dir), the fuzzy PID, our classic PID and "
                    "the thesis's classic PID, and any --anfis controllers.")
    sp.add_argument("loop", choices=tuple(AXES), help="the loop: " + ", ".join(AXES))
    sp.add_argument("--json", action="store_true",
                    help="print the comparison (rows, provenance) as JSON")
    add_turbulence(sp, 11, "seed 11 (the first of the evaluation seeds 11-15)")
    sp.add_argument("--anfis", nargs="*", metavar="NAME",
                    help="add trained ANFIS controllers (see `jsbcub anfis list`)")
    sp.add_argument("--tuned-dir", default=str(TUNED_DIR), metavar="DIR",
                    help="input: folder of the tuned LOOP_KIND.json files (default "
                         "controllers/tuned)")
    sp.add_argument("--out", metavar="DIR",
                    help="also write comparison.json, comparison.png (the controllers' step "
                         "and doublet responses overlaid) and provenance.json into exactly "
                         "DIR")
    add_figure_format(sp)
    add_aircraft(sp)
    sp.set_defaults(func=cmd_compare)
