"""The ``jsbcub anfis`` command: train and fly the ANFIS controllers (thesis chapter 7).

    jsbcub anfis list
    jsbcub anfis train NAME [--epochs 30] [--seed 1] [--flights N] [--duration S]
                            [--record] [--out DIR] [--no-plots] [--install] [--json]
                            [--aircraft NAME]
    jsbcub anfis fly NAME [--scenario FILE | --manoeuvre KIND] [--airspeed 15]
                          [--altitude 150] [--aircraft NAME] [--compare]
                          [--models-dir DIR] [--out DIR]
                          [--json] [--turbulence [SEED]]

``train`` records the controller's data from the classical autopilot (or reuses a
matching data file, from --out or the installed controllers/anfis/data), trains one ANFIS
per output and writes into exactly ``--out`` (default ``runs/anfis/NAME``): ``NAME.json``,
``data/NAME.npz`` + ``data/NAME.json``, the figures under ``figures/``, ``summary.json`` and
``provenance.json``, all or none. Only ``--install`` also replaces the committed
``controllers/anfis/NAME.json`` and its data. ``fly`` flies the trained controller on the
nonlinear model: on its default manoeuvre (pitch step or bank step) at a trim point, or on
a scenario TOML file, in which ``anfis:NAME`` is flown as written or, if the file names
only classical loops, put in place of the loops the controller replaces. ``--compare``
also flies the teacher. Importing this module is cheap: the heavy modules load when a
command runs.
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path
from typing import Any

from .args import (
    add_figure_format,
    add_turbulence,
    airspeed,
    altitude,
    command_line,
    duration,
    int_at_least,
)

__all__ = ["add_parsers", "cmd_anfis", "substitute_loops"]


def add_parsers(subparsers: Any) -> None:
    """Add the ``anfis`` command (with ``list``, ``train``, ``fly``) to a subparsers object
    of argparse; its handler is :func:`cmd_anfis` (set as ``func``)."""
    fmt = argparse.RawDescriptionHelpFormatter
    p = subparsers.add_parser("anfis", help="ANFIS controllers (thesis ch. 7): list, train, "
                              "fly", description=__doc__, formatter_class=fmt)
    sub = p.add_subparsers(dest="anfis_command", required=True, metavar="SUBCOMMAND")
    sub.add_parser("list", help="the controllers, their inputs, which are trained",
                   description="List the ANFIS controllers: inputs, outputs, the loops each "
                               "replaces, and which are trained in the models folder.")
    t = sub.add_parser(
        "train", help="record data from the classical autopilot, train, save",
        description="Record (or reuse) the controller's data from the classical teacher, "
                    "train one ANFIS per output (hybrid learning) and write into exactly "
                    "--out: NAME.json, data/NAME.npz, data/NAME.json, figures/*.png (thesis "
                    "Figs 7.7-7.10), summary.json, provenance.json. The committed "
                    "controllers/anfis/ files change only with --install.")
    t.add_argument("name", help="controller name (see `jsbcub anfis list`)")
    t.add_argument("--epochs", type=int_at_least(0, 10000, "epochs"), default=30,
                   help="hybrid-learning epochs (default 30)")
    t.add_argument("--seed", type=int_at_least(0, 99, "data seed"), default=1,
                   help="data seed: excitation, turbulence, split (0..99, default 1)")
    t.add_argument("--flights", type=int_at_least(2, 1000, "flights"), default=None,
                   help="flights to record (default: the controller's, 12 or 16)")
    t.add_argument("--duration", type=duration, default=None,
                   help="seconds per recorded flight (default: the controller's)")
    t.add_argument("--record", action="store_true",
                   help="record the data again even if a matching file exists")
    t.add_argument("--out", default=None, metavar="DIR",
                   help="output folder, exactly (default runs/anfis/NAME)")
    t.add_argument("--no-plots", action="store_true",
                   help="skip the figures (training curves, MFs before/after, surface)")
    t.add_argument("--install", action="store_true",
                   help="also replace the committed controllers/anfis/NAME.json and "
                        "data/NAME.{npz,json}")
    t.add_argument("--aircraft", default=None, metavar="NAME",
                   help="aircraft whose classical teacher is recorded (default j3cub; "
                        "another flies its own design classical_NAME if there is one)")
    t.add_argument("--json", action="store_true",
                   help="print the summary (with provenance) as JSON")
    f = sub.add_parser(
        "fly", help="fly a trained controller and print its metrics",
        description="Fly a trained ANFIS controller on JSBSim: its default manoeuvre "
                    "(--manoeuvre) at a trim point, or a scenario file in which it replaces "
                    "the loops it learnt; --compare also flies the classical teacher (drawn "
                    "dashed on the figure). With --out, flight.csv, flight.png (--format "
                    "svg|pdf), metrics.json and provenance.json go into exactly that folder.")
    f.add_argument("name", help="controller name (see `jsbcub anfis list`)")
    g = f.add_mutually_exclusive_group()
    g.add_argument("--scenario", default=None,
                   help="scenario TOML file, or the name of a bundled one (pitch_step)")
    g.add_argument("--manoeuvre", default=None, help="pitch_step, pitch_doublet, bank_step, "
                   "bank_doublet or heading_step (default: the controller's step)")
    f.add_argument("--airspeed", type=airspeed, default=15.0,
                   help="trim airspeed of the manoeuvre, m/s (default 15)")
    f.add_argument("--altitude", type=altitude, default=150.0,
                   help="trim altitude of the manoeuvre, m (default 150)")
    f.add_argument("--aircraft", default=None, metavar="NAME",
                   help="aircraft under aircraft/ flown (default: the scenario's own, j3cub "
                        "if it names none), its classical loops its own design "
                        "(classical_NAME if there is one); the ANFIS controller is the one in "
                        "--models-dir (the committed ones are trained on j3cub)")
    f.add_argument("--compare", action="store_true", help="also fly the classical teacher")
    f.add_argument("--models-dir", default=None,
                   help="input: folder of the trained NAME.json (default controllers/anfis)")
    f.add_argument("--out", default="", metavar="DIR",
                   help="folder, exactly, for flight.csv, flight.png, metrics.json, "
                        "provenance.json (default: none written)")
    f.add_argument("--json", action="store_true",
                   help="print the metrics (with provenance) as JSON")
    add_turbulence(f, True, "the --scenario file's own seed, or 11 for a --manoeuvre")
    add_figure_format(f)
    p.set_defaults(func=cmd_anfis)


def cmd_anfis(args: argparse.Namespace) -> int:
    """Handler of ``jsbcub anfis ...``; returns the exit code."""
    return {"list": _list, "train": _train, "fly": _fly}[args.anfis_command](args)


def _list(args: argparse.Namespace) -> int:
    from ..anfis.control import SPECS, trained_controllers
    have = set(trained_controllers())
    for s in SPECS.values():
        print(f"{s.name:<24}{'trained' if s.name in have else 'not trained':<13}"
              f"replaces {', '.join(s.replaces)}")
        for o in s.outputs:
            outer = f" (+ outer integrator on {o.outer_integral})" if o.outer_integral else ""
            print(f"{'':<24}{', '.join(o.inputs)} -> {o.channel}{outer}")
    return 0


def _train(args: argparse.Namespace) -> int:
    from ..anfis.control import _models_dir, get_spec
    from ..anfis.train import train_controller
    from ..io import check_out_dir, output_set, write_json
    from ..provenance import provenance, write_provenance
    name = get_spec(args.name).name          # unknown name: the error lists the valid ones
    from .args import aircraft_of
    aircraft = aircraft_of(args)
    if args.install and aircraft != "j3cub":
        from ..errors import InputError
        raise InputError(f"--install with --aircraft {aircraft}: the committed "
                         f"controllers/anfis/ are trained on j3cub; valid: --out DIR (fly it "
                         f"with jsbcub anfis fly {name} --models-dir DIR --aircraft {aircraft})")
    out = check_out_dir(args.out if args.out is not None else Path("runs") / "anfis" / name)
    installed = _models_dir(None)
    progress = None if args.json else (lambda msg: print("  " + msg, flush=True))
    t0 = time.perf_counter()
    cmd = command_line(args)
    files = [f"{name}.json", f"data/{name}.npz", f"data/{name}.json"]
    with output_set(out) as stage:
        res = train_controller(name, epochs=args.epochs, seed=args.seed, directory=stage,
                               n_flights=args.flights, flight_duration_s=args.duration,
                               record=args.record, progress=progress,
                               data_dirs=[out, installed], command=cmd, aircraft=aircraft)
        plots = [] if args.no_plots else _plot_trained(res["file"], stage / "figures")
        res.update(file=str(out / files[0]), data=str(out / files[1]),
                   plots=[str(out / "figures" / Path(f).name) for f in plots])
        res["provenance"] = prov = provenance(command=cmd, seeds={"data": args.seed},
                                              extra={"wall_s": time.perf_counter() - t0})
        write_json(stage / "summary.json", res)
        write_provenance(stage, prov)
    if args.install:
        with output_set(installed) as stage:
            for f in files:
                (stage / f).parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(out / f, stage / f)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"{res['name']}: {'recorded' if res['recorded'] else 'reused'} data, "
          f"{res['epochs']} epochs, seed {res['seed']}, {prov['wall_s']:.1f} s")
    print(f"  {'output':<9}{'inputs':<40}{'n_train':>8}{'n_check':>8}{'train RMSE':>12}"
          f"{'check RMSE':>12}{'target RMS':>12}")
    for ch, r in res["outputs"].items():
        print(f"  {ch:<9}{', '.join(r['inputs']):<40}{r['n_train']:>8}{r['n_check']:>8}"
              f"{r['train_rmse']:>12.3e}{r['check_rmse']:>12.3e}{r['target_rms']:>12.3e}")
    print(f"  thesis training RMSE: {res['thesis_train_rmse']:.3g} (units not stated there); "
          "RMSE here in rad of surface command")
    print(f"wrote in {out}: {', '.join(files)}, summary.json, provenance.json"
          + (f" and {len(res['plots'])} figures in figures/" if res["plots"] else ""))
    if args.install:
        print(f"installed {', '.join(str(installed / f) for f in files)}")
    return 0


def _plot_trained(path: str, out: Path) -> list[str]:
    """Figs 7.7-7.10 of each output of a trained controller file: training/checking RMSE
    per epoch, MFs before and after training, the surface over its first two inputs."""
    from ..anfis.model import ANFIS
    from ..anfis.plots import plot_mfs, plot_surface, plot_training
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
    from ..anfis.control import get_spec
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
    from ..anfis.control import get_spec
    from ..anfis.train import scenario_dict
    from ..resources import resolve_scenario
    from ..scenario import MODERATE_W20_MPS, load_scenario, parse_scenario
    if not args.scenario:
        seed = 11 if args.turbulence is True else args.turbulence   # None: calm air
        kw = {"airspeed_mps": args.airspeed, "altitude_m": args.altitude,
              "turbulence_seed": seed}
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
    if args.turbulence is not None:
        seed = sc.seed if args.turbulence is True else args.turbulence
        for s in (sc, teacher):
            s.environment = dict(s.environment) | {"turbulence": {
                "model": "dryden", "w20_mps": MODERATE_W20_MPS, "seed": seed}}
    return sc, teacher


def _fly(args: argparse.Namespace) -> int:
    from ..anfis.control import get_spec, models_dir
    from ..io import check_out_dir
    from ..provenance import provenance
    from ..scenario import run_scenario
    get_spec(args.name)
    sc, teacher = _scenarios(args)
    if args.aircraft is not None:        # --aircraft overrides the scenario's `aircraft`
        import dataclasses

        from ..loops import classical_gains_for
        from .args import aircraft_of
        ac = aircraft_of(args)          # the classical loops: that aircraft's own design
        sc, teacher = (dataclasses.replace(x, aircraft=ac, gains=classical_gains_for(ac))
                       if x.gains == "classical" else dataclasses.replace(x, aircraft=ac)
                       for x in (sc, teacher))
    out = check_out_dir(args.out) if args.out else None
    turb = sc.environment.get("turbulence") or {}
    src = Path(sc.source) if Path(sc.source).is_file() else None
    prov = provenance(command=command_line(args), scenario=src,
                      seeds={"scenario": sc.seed, "turbulence": turb.get("seed")})
    overlays: dict[str, Any] = {}
    t = None
    if args.compare:          # the teacher first: its flight is drawn on the ANFIS figure
        replaced = [lp for lp in teacher.loops if lp not in sc.loops]
        t = run_scenario(teacher, None, on_log=lambda log: overlays.update(
            {"teacher " + ", ".join(replaced): log}))
        t["loops"] = list(teacher.loops)
    kw = {"provenance": prov, "figure_format": args.format, "overlays": overlays,
          "figure_label": ", ".join(lp for lp in sc.loops if lp.startswith("anfis:"))}
    if args.models_dir:
        with models_dir(args.models_dir):
            res = run_scenario(sc, out, **kw)
    else:
        res = run_scenario(sc, out, **kw)
    res["loops"] = list(sc.loops)
    results = {"anfis": res}
    if t is not None:
        results["teacher"] = t
    if args.json:
        print(json.dumps((results if args.compare else res) | {"provenance": prov}, indent=2))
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
        print(f"wrote {out}/flight.csv, flight.{args.format}, metrics.json, provenance.json")
    return 0
