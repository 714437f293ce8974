"""The ``jsbcub anfis`` command: train and fly the ANFIS controllers (thesis chapter 7).

    jsbcub anfis list
    jsbcub anfis train NAME [--epochs 30] [--seed 1] [--flights N] [--duration S]
                            [--record] [--models-dir DIR] [--json]
    jsbcub anfis fly NAME [--scenario FILE | --manoeuvre KIND] [--airspeed 15]
                          [--altitude 150] [--turbulence-seed S] [--compare]
                          [--models-dir DIR] [--out DIR] [--json]

``train`` records the controller's data from the classical autopilot (or reuses a
matching data file), trains one ANFIS per output and writes ``controllers/anfis/NAME.json``
(``--models-dir`` elsewhere). ``fly`` flies the trained controller on the nonlinear model:
on its default manoeuvre (pitch step or bank step) at a trim point, or on a scenario TOML
file, in which ``anfis:NAME`` is flown as written or, if the file names only classical
loops, put in place of the loops the controller replaces. ``--compare`` also flies the
teacher. Importing this module is cheap: the heavy modules load when a command runs.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

__all__ = ["add_anfis_parser", "cmd_anfis", "substitute_loops"]


def add_anfis_parser(subparsers: Any) -> None:
    """Add the ``anfis`` command (with ``list``, ``train``, ``fly``) to a subparsers object
    of argparse; its handler is :func:`cmd_anfis` (set as ``func``)."""
    p = subparsers.add_parser("anfis", help="ANFIS controllers (thesis ch. 7): list, train, "
                              "fly", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="anfis_command", required=True)
    sub.add_parser("list", help="the controllers, their inputs, which are trained")
    t = sub.add_parser("train", help="record data from the classical autopilot, train, save")
    t.add_argument("name", help="controller name (see `jsbcub anfis list`)")
    t.add_argument("--epochs", type=int, default=30, help="hybrid-learning epochs (30)")
    t.add_argument("--seed", type=int, default=1, help="data seed: excitation, turbulence, "
                   "split (0..99)")
    t.add_argument("--flights", type=int, default=None, help="flights to record (default: "
                   "the controller's, 12 or 16)")
    t.add_argument("--duration", type=float, default=None, help="seconds per flight")
    t.add_argument("--record", action="store_true",
                   help="record the data again even if a matching file exists")
    t.add_argument("--models-dir", default=None, help="folder of the trained files "
                   "(default controllers/anfis)")
    t.add_argument("--plots", default="out/anfis", help="folder for the figures of each "
                   "output (training curves, MFs before/after, surface: thesis Figs "
                   "7.7-7.10); '' for none")
    t.add_argument("--json", action="store_true", help="print the summary as JSON")
    f = sub.add_parser("fly", help="fly a trained controller and print its metrics")
    f.add_argument("name", help="controller name (see `jsbcub anfis list`)")
    g = f.add_mutually_exclusive_group()
    g.add_argument("--scenario", default=None,
                   help="scenario TOML file, or the name of a bundled one (pitch_step)")
    g.add_argument("--manoeuvre", default=None, help="pitch_step, pitch_doublet, bank_step, "
                   "bank_doublet or heading_step (default: the controller's step)")
    f.add_argument("--airspeed", type=float, default=15.0, help="trim airspeed, m/s")
    f.add_argument("--altitude", type=float, default=150.0, help="trim altitude, m")
    f.add_argument("--turbulence-seed", type=int, default=None,
                   help="moderate Dryden turbulence with this seed (default none)")
    f.add_argument("--compare", action="store_true", help="also fly the classical teacher")
    f.add_argument("--models-dir", default=None, help="folder of the trained files")
    f.add_argument("--out", default="", help="folder for flight.csv, flight.png, "
                   "metrics.json ('' for none)")
    f.add_argument("--json", action="store_true", help="print the metrics as JSON")
    p.set_defaults(func=cmd_anfis)


def cmd_anfis(args: argparse.Namespace) -> int:
    """Handler of ``jsbcub anfis ...``; returns the exit code."""
    return {"list": _list, "train": _train, "fly": _fly}[args.anfis_command](args)


def _list(args: argparse.Namespace) -> int:
    from .control import SPECS, trained_controllers
    have = set(trained_controllers())
    for s in SPECS.values():
        print(f"{s.name:<24}{'trained' if s.name in have else 'not trained':<13}"
              f"replaces {', '.join(s.replaces)}")
        for o in s.outputs:
            outer = f" (+ outer integrator on {o.outer_integral})" if o.outer_integral else ""
            print(f"{'':<24}{', '.join(o.inputs)} -> {o.channel}{outer}")
    return 0


def _train(args: argparse.Namespace) -> int:
    from .control import get_spec, models_dir, train_controller
    get_spec(args.name)                      # unknown name: the error lists the valid ones
    if args.epochs < 0:
        raise ValueError(f"--epochs {args.epochs} must be >= 0")
    progress = None if args.json else (lambda msg: print("  " + msg, flush=True))
    t0 = time.perf_counter()
    kw = {"epochs": args.epochs, "seed": args.seed, "n_flights": args.flights,
          "flight_duration_s": args.duration, "record": args.record, "progress": progress}
    if args.models_dir:
        with models_dir(args.models_dir):
            res = train_controller(args.name, **kw)
    else:
        res = train_controller(args.name, **kw)
    res["wall_s"] = time.perf_counter() - t0
    if args.plots:
        res["plots"] = _plot_trained(res["file"], Path(args.plots) / args.name)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"{res['name']}: {'recorded' if res['recorded'] else 'reused'} {res['data']}, "
          f"{res['epochs']} epochs, seed {res['seed']}, {res['wall_s']:.1f} s")
    print(f"  {'output':<9}{'inputs':<40}{'n_train':>8}{'n_check':>8}{'train RMSE':>12}"
          f"{'check RMSE':>12}{'target RMS':>12}")
    for ch, r in res["outputs"].items():
        print(f"  {ch:<9}{', '.join(r['inputs']):<40}{r['n_train']:>8}{r['n_check']:>8}"
              f"{r['train_rmse']:>12.3e}{r['check_rmse']:>12.3e}{r['target_rms']:>12.3e}")
    print(f"  thesis training RMSE: {res['thesis_train_rmse']:.3g} (units not stated there); "
          "RMSE here in rad of surface command")
    print(f"wrote {res['file']}" + (f" and {len(res['plots'])} figures in "
                                      f"{Path(args.plots) / args.name}" if args.plots else ""))
    return 0


def _plot_trained(path: str, out: Path) -> list[str]:
    """Figs 7.7-7.10 of each output of a trained controller file: training/checking RMSE
    per epoch, MFs before and after training, the surface over its first two inputs."""
    from .model import ANFIS
    from .plots import plot_mfs, plot_surface, plot_training
    doc = json.loads(Path(path).read_text())
    files = []
    for o in doc["outputs"]:
        model = ANFIS.from_dict(o["model"])
        ch, names = o["channel"], o["inputs"]
        title = f"{doc['name']}: {', '.join(names)} -> {ch}"
        if model.history is not None:
            files.append(plot_training(model.history, out / f"{ch}_training.png", title))
        files.append(plot_mfs(model, out / f"{ch}_mfs.png", names, title=title))
        files.append(plot_surface(model, out / f"{ch}_surface.png", (0, 1),
                                  input_names=names, output_name=ch, title=title))
    return [str(f) for f in files]


def substitute_loops(name: str, loops: list[str]) -> list[str]:
    """A scenario's loop list with controller ``name`` flown: as is if it already names
    ``anfis:<name>``, else with the loops the controller replaces swapped for it (at the
    first one's place). ValueError if the list has none of them."""
    from .control import get_spec
    spec = get_spec(name)
    tag = f"anfis:{name}"
    if tag in loops:
        return list(loops)
    if not any(lp in spec.replaces for lp in loops):
        raise ValueError(f"the scenario's loops ({', '.join(loops) or 'none'}) contain none "
                         f"of the loops {name!r} replaces ({', '.join(spec.replaces)}) nor "
                         f"{tag!r}")
    out: list[str] = []
    for lp in loops:
        if lp in spec.replaces:
            if tag not in out:
                out.append(tag)
        else:
            out.append(lp)
    return out


def _scenarios(args: argparse.Namespace) -> tuple[Any, Any]:
    """(ANFIS scenario, teacher scenario) as Scenario objects."""
    from ..resources import resolve_scenario
    from ..scenario import MODERATE_W20_MPS, load_scenario, parse_scenario
    from .control import get_spec, scenario_dict
    if not args.scenario:
        kw = {"airspeed_mps": args.airspeed, "altitude_m": args.altitude,
              "turbulence_seed": args.turbulence_seed}
        return (parse_scenario(scenario_dict(args.name, args.manoeuvre, **kw)),
                parse_scenario(scenario_dict(args.name, args.manoeuvre, teacher=True, **kw)))
    path = resolve_scenario(args.scenario)      # a bare name: a bundled scenario
    sc, teacher = load_scenario(path), load_scenario(path)
    tag = f"anfis:{args.name}"
    classical = list(sc.loops)
    if tag in classical:              # the teacher flies the loops the controller replaces
        i = classical.index(tag)
        classical[i:i + 1] = list(get_spec(args.name).replaces)
    teacher.loops, teacher.name = classical, f"teacher_{sc.name}"
    sc.loops = substitute_loops(args.name, sc.loops)
    if args.turbulence_seed is not None:
        for s in (sc, teacher):
            s.environment = dict(s.environment) | {"turbulence": {
                "model": "dryden", "w20_mps": MODERATE_W20_MPS, "seed": args.turbulence_seed}}
    return sc, teacher


def _fly(args: argparse.Namespace) -> int:
    from ..scenario import run_scenario
    from .control import get_spec, models_dir
    get_spec(args.name)
    sc, teacher = _scenarios(args)
    out = Path(args.out) / sc.name if args.out else None
    if args.models_dir:
        with models_dir(args.models_dir):
            res = run_scenario(sc, out)
    else:
        res = run_scenario(sc, out)
    res["loops"] = list(sc.loops)
    results = {"anfis": res}
    if args.compare:
        t = run_scenario(teacher, None)
        t["loops"] = list(teacher.loops)
        results["teacher"] = t
    if args.json:
        print(json.dumps(results if args.compare else res, indent=2))
        return 0
    for who, r in results.items():
        state = "DIVERGED " + r.get("error", "") if r["diverged"] else "ok"
        print(f"{who} ({', '.join(r['loops'])}): {r['scenario']}: {state}")
        for sig, m in r["metrics"].items():
            print(f"  {sig:<10}" + "  ".join(f"{k} {v:.4g}" if v is not None else f"{k} -"
                                            for k, v in m.items()))
        if not r["diverged"]:
            print(f"  max |beta| {r['max_abs_beta_deg']:.2f} deg, max alpha "
                  f"{r['max_alpha_deg']:.2f} deg")
    if out:
        print(f"wrote {out}/flight.csv, flight.png, metrics.json")
    return 0
