"""Command line: `jsbcub trim|linearize|modes|main|validate|fly|build-aircraft|tune|compare|anfis`.

Every command takes --airspeed (m/s, default 15) and --altitude (m, default 150); values are
SI and radians. Without --json a readable table prints our value beside the thesis's; with
--json one JSON object, which (like every JSON file a command writes) carries a
`provenance` object: jsbcub version, git commit and dirty flag, dependency versions, the
command line, scenario file hash and seeds (jsbcub.provenance). `--out DIR` is exactly the
folder written; committed files (controllers/, aircraft/) change only with --install.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["main"]

# Thesis Table 3.2 (units of throttle and elevator unclear in the thesis, docs/thesis.md#trim).
THESIS_TRIM = {"alpha_rad": math.radians(0.0142), "theta_rad": 0.0, "elevator_rad": 0.0164,
               "throttle": 0.0142, "lift_n": 53.92, "drag_n": 2.688}


def _common(p: argparse.ArgumentParser, json_help: str = "print one JSON object (with "
            "provenance) instead of the table") -> None:
    from .cliargs import ALTITUDE_RANGE_M, airspeed, altitude
    p.add_argument("--airspeed", type=airspeed, default=15.0,
                   help="true airspeed of the trim point, m/s (default 15)")
    p.add_argument("--altitude", type=altitude, default=150.0,
                   help="altitude of the trim point above MSL, m (default 150; "
                        f"{ALTITUDE_RANGE_M[0]:g}..{ALTITUDE_RANGE_M[1]:g})")
    p.add_argument("--json", action="store_true", help=json_help)


def _provenance(args: argparse.Namespace, **kw) -> dict:
    """The provenance object of this command (jsbcub.provenance), its command line."""
    from .cliargs import command_line
    from .provenance import provenance
    return provenance(command=command_line(args), **kw)


def _print_json(args: argparse.Namespace, obj: dict) -> None:
    print(json.dumps(obj | {"provenance": _provenance(args)}, indent=2))


def _trimmed(args: argparse.Namespace):
    from .sim import Simulator
    from .trim import trim
    sim = Simulator()
    return sim, trim(sim, airspeed=args.airspeed, altitude=args.altitude)


def trim_json(tr) -> dict:
    """The `trim --json` object."""
    return {"airspeed_mps": tr.airspeed_mps, "altitude_m": tr.altitude_m,
            "alpha_rad": tr.alpha_rad, "theta_rad": tr.theta_rad, "throttle": tr.throttle,
            "elevator_rad": tr.elevator_rad, "aileron_rad": tr.aileron_rad,
            "rudder_rad": tr.rudder_rad, "thrust_n": tr.thrust_n, "lift_n": tr.lift_n,
            "drag_n": tr.drag_n, "rpm": tr.rpm, "residuals": dict(tr.residuals)}


def trim_table(tr) -> str:
    rows = [("airspeed_mps", tr.airspeed_mps, 15.0), ("altitude_m", tr.altitude_m, 150.0)]
    for k in ("alpha_rad", "theta_rad", "elevator_rad", "throttle", "lift_n", "drag_n"):
        rows.append((k, getattr(tr, k), THESIS_TRIM[k]))
    rows += [("aileron_rad", tr.aileron_rad, 0.0), ("rudder_rad", tr.rudder_rad, 0.0),
             ("thrust_n", tr.thrust_n, None), ("rpm", tr.rpm, None),
             ("weight_n", tr.weight_n, 53.74)]
    out = [f"{'quantity':<16}{'jsbcub':>14}{'thesis':>14}{'difference':>14}"]
    for k, ours, th in rows:
        if th is None:
            out.append(f"{k:<16}{ours:>14.5g}{'-':>14}{'-':>14}")
        else:
            out.append(f"{k:<16}{ours:>14.5g}{th:>14.5g}{ours - th:>14.4g}")
    out.append("residual accelerations: " + ", ".join(
        f"{k} {v:.2e}" for k, v in tr.residuals.items()))
    out.append("(thesis throttle/elevator units are unclear, its L/D of 20 optimistic: "
               "see docs/thesis.md#trim)")
    return "\n".join(out)


def modes_table(ma) -> str:
    from .modes import THESIS_EFFECTIVENESS, THESIS_MODES
    out = [f"{'mode':<14}{'eigenvalue':>24}{'wn rad/s':>10}{'zeta':>8}{'period s':>10}"
           f"{'tau s':>9}   thesis (eigenvalue / wn zeta or tau)"]
    for name, m in ma.modes.items():
        ev = m.eigenvalue
        th = THESIS_MODES[name]
        tev = th["eigenvalue"]
        ref = (f"{tev.real:.4g}{tev.imag:+.4g}i / wn {th['wn_radps']:.4g} zeta "
               f"{th['zeta']:.3g}" if "wn_radps" in th else
               f"{tev.real:.4g} / tau {th['time_constant_s']:.4g}")
        per = f"{m.period_s:.3f}" if m.period_s else "-"
        out.append(f"{name:<14}{ev.real:>12.4f}{ev.imag:>+11.4f}i{m.wn_radps:>10.4f}"
                   f"{m.zeta:>8.3f}{per:>10}{m.time_constant_s:>9.4f}   {ref}")
    out.append("")
    out.append("phasor eigenvectors (largest component 1 at 0 deg, SI units; thesis eq. 4.10):")
    for name, m in ma.modes.items():
        out.append(f"  {name:<13}" + "  ".join(
            f"{s} {mag:.4f}<{ang:7.2f}" for s, (mag, ang) in m.eigenvector.items()))
    out.append("")
    out.append(f"{'effectiveness ratio':<34}{'jsbcub':>10}{'thesis':>10}")
    for k, v in ma.effectiveness.items():
        out.append(f"{k:<34}{v:>10.3f}{THESIS_EFFECTIVENESS[k]:>10.2f}")
    out.append("(ratios use inputs in the thesis's units: surfaces in deg, throttle as "
               "specific force m/s^2)")
    return "\n".join(out)


def cmd_trim(args: argparse.Namespace) -> int:
    _, tr = _trimmed(args)
    if args.json:
        _print_json(args, trim_json(tr))
    else:
        print(trim_table(tr))
    return 0


def cmd_linearize(args: argparse.Namespace) -> int:
    from .linearize import linearize
    sim, tr = _trimmed(args)
    lin = linearize(sim, tr)
    if args.json:
        _print_json(args, lin.to_dict())
        return 0
    np.set_printoptions(precision=4, suppress=True, linewidth=140)
    for name in ("longitudinal", "lateral"):
        s = getattr(lin, name)
        print(f"{name}: states {list(s.state_labels)}, inputs {list(s.input_labels)}")
        print("A =\n", np.asarray(s.A))
        print("B =\n", np.asarray(s.B))
    print("(full 12-state model with --json; the thesis prints no A/B, compare modes)")
    return 0


def cmd_modes(args: argparse.Namespace) -> int:
    from .linearize import linearize
    from .modes import analyse_modes
    sim, tr = _trimmed(args)
    ma = analyse_modes(linearize(sim, tr))
    if args.json:
        _print_json(args, ma.to_dict())
    else:
        print(modes_table(ma))
    return 0


def cmd_main(args: argparse.Namespace) -> int:
    """Trim, linearize, modes against the thesis, then a free flight logged to exactly
    --out: free_flight.csv, free_flight.png, summary.json, provenance.json (all or none)."""
    from .flight import fly
    from .io import check_out_dir, output_set, write_json
    from .linearize import linearize
    from .modes import analyse_modes
    from .provenance import write_provenance
    out = check_out_dir(args.out)
    sim, tr = _trimmed(args)
    lin = linearize(sim, tr)
    ma = analyse_modes(lin)
    if not args.json:
        print(f"== trim at {args.airspeed:g} m/s, {args.altitude:g} m ==")
        print(trim_table(tr))
        print("\n== modes ==")
        print(modes_table(ma))
    t0 = time.perf_counter()
    log = fly(sim, args.duration, log_every=6)
    wall = time.perf_counter() - t0
    alt = log.signal("altitude_m")
    vt = log.signal("airspeed_mps")
    prov = _provenance(args, extra={"wall_s": wall})
    summary = {"trim": trim_json(tr), "modes": ma.to_dict(),
               "free_flight": {"duration_s": args.duration,
                               "altitude_dev_m": float(np.max(np.abs(alt - alt[0]))),
                               "airspeed_dev_mps": float(np.max(np.abs(vt - vt[0])))},
               "files": ["free_flight.csv", "free_flight.png", "summary.json",
                         "provenance.json"],
               "provenance": prov}
    with output_set(out) as stage:
        log.to_csv(stage / "free_flight.csv")
        log.plot(stage / "free_flight.png", f"Free flight from trim, {args.airspeed:g} m/s, "
                 f"{args.altitude:g} m")
        write_json(stage / "summary.json", summary)
        write_provenance(stage, prov)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    ff = summary["free_flight"]
    print(f"\n== {args.duration:g} s free flight from trim (in {wall:.2f} s wall) ==")
    print(f"max |altitude - trim| {ff['altitude_dev_m']:.3f} m, "
          f"max |airspeed - trim| {ff['airspeed_dev_mps']:.4f} m/s")
    print(f"wrote {out / 'free_flight.csv'}, {out / 'free_flight.png'}, "
          f"{out / 'summary.json'}, {out / 'provenance.json'}")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    """Open-loop validation figure groups (thesis sec. 4.3, Appendix B, Fig. 4.3), written
    to exactly --out (default out/validate/GROUP)."""
    from . import reports
    from .io import check_out_dir
    out = check_out_dir(args.out if args.out is not None else Path("out/validate") / args.group)
    prov = _provenance(args)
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


def _default_out(base: str, name: str) -> Path:
    """``base/name`` for a default output folder: `name` (a scenario's) must be one plain
    folder name, so that nothing is written outside `base`."""
    if not name or name in (".", "..") or Path(name).name != name or "\\" in name:
        raise ValueError(f"scenario name {name!r} is not a plain folder name (letters, "
                         f"digits, '_', '-', '.'); give --out DIR")
    return Path(base) / name


def cmd_fly(args: argparse.Namespace) -> int:
    """Fly a scenario TOML: flight.csv, flight.png, metrics.json, provenance.json in exactly
    --out (default out/fly/SCENARIO_NAME; '' for none)."""
    from .io import check_out_dir
    from .resources import resolve_scenario
    from .scenario import load_scenario, run_scenario
    sc = load_scenario(resolve_scenario(args.scenario))     # a bare name: a bundled one
    if args.out is None:
        out = _default_out("out/fly", sc.name)
    else:
        out = Path(args.out) if args.out else None
    if out is not None:
        check_out_dir(out)
    turb = False if args.turbulence is None else args.turbulence
    seed = sc.seed if turb is True else (None if turb is False else turb)
    src = Path(sc.source) if Path(sc.source).is_file() else None
    prov = _provenance(args, scenario=src, seeds={"scenario": sc.seed, "turbulence": seed})
    res = run_scenario(sc, out, turbulence=turb, provenance=prov)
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
        print(f"wrote {out}/flight.csv, flight.png, metrics.json, provenance.json")
    return 0


def _aircraft_dir() -> Path:
    """The installed aircraft folder (aircraft/j3cub) that --install replaces files in."""
    try:
        from .resources import aircraft_dir
        return Path(aircraft_dir()) / "j3cub"
    except ImportError:
        from .airframe import AIRCRAFT_DIR
        return AIRCRAFT_DIR / "j3cub"


def cmd_build_aircraft(args: argparse.Namespace) -> int:
    """Render j3cub.xml and the aircraft README's coefficient table from coefficients.toml
    into exactly --out (default runs/aircraft); --install replaces them in aircraft/j3cub/."""
    from .airframe import load_airframe, render_aircraft_xml
    from .io import check_out_dir, output_set, write_text
    from .provenance import write_provenance
    out = check_out_dir(args.out)
    installed = _aircraft_dir()
    a = load_airframe()
    xml = render_aircraft_xml(a)
    readme = _readme_with_table(a, installed / "README.md")
    with output_set(out) as stage:
        write_text(stage / "j3cub.xml", xml)
        write_text(stage / "README.md", readme)
        write_provenance(stage, _provenance(args))
    print(f"wrote {out / 'j3cub.xml'}, {out / 'README.md'}, {out / 'provenance.json'}")
    if args.install:
        with output_set(installed) as stage:
            write_text(stage / "j3cub.xml", xml)
            write_text(stage / "README.md", readme)
        print(f"installed {installed / 'j3cub.xml'}, {installed / 'README.md'}")
    return 0


def _readme_with_table(a, readme: Path) -> str:
    """The aircraft README with its coefficient table (between the markers) re-rendered."""
    from .airframe import render_coefficient_table
    begin, end = "<!-- coefficients:begin -->", "<!-- coefficients:end -->"
    text = readme.read_text() if readme.exists() else f"{begin}\n{end}\n"
    if begin not in text or end not in text:
        raise ValueError(f"{readme} lacks the markers {begin} ... {end}")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + render_coefficient_table(a) + end + tail


def _sub(sub, name: str, help_: str, description: str = "") -> argparse.ArgumentParser:
    """A subcommand: `help_` in `jsbcub --help`, help and description in its own --help."""
    return sub.add_parser(name, help=help_, description=(help_[0].upper() + help_[1:]
                                                          + (". " + description
                                                             if description else ".")))


def build_parser() -> argparse.ArgumentParser:
    """The jsbcub argument parser (every subcommand's parser a jsbcub.cliargs.Parser)."""
    from . import __version__
    from .cliargs import Parser, add_turbulence, duration, int_at_least
    p = Parser(prog="jsbcub", description=__doc__.split("\n\n")[0] + "\n\n"
               + __doc__.split("\n\n")[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"jsbcub {__version__}",
                   help="print the version and exit")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, fn, help_, desc in (
            ("trim", cmd_trim, "trim the nonlinear model at one airspeed and altitude",
             "Prints alpha, theta, throttle, surfaces, lift, drag beside the thesis's "
             "Table 3.2, and the residual accelerations."),
            ("linearize", cmd_linearize, "linear models (A, B) at a trim point",
             "The full 12-state model and its longitudinal and lateral parts (JSON with "
             "--json)."),
            ("modes", cmd_modes, "the five modes against the thesis",
             "Eigenvalues, natural frequency, damping, period, time constant and phasor "
             "eigenvectors of short period, phugoid, roll, spiral, Dutch roll.")):
        sp = _sub(sub, name, help_, desc)
        _common(sp)
        sp.set_defaults(func=fn)
    sp = _sub(sub, "main", "trim, linearize, modes, then a logged free flight",
              "Writes free_flight.csv (units in the column names), free_flight.png, "
              "summary.json and provenance.json into exactly --out, all or none.")
    _common(sp, json_help="print the summary (trim, modes, free flight, provenance) as one "
                          "JSON object instead of the tables")
    sp.add_argument("--duration", type=duration, default=60.0,
                    help="free-flight time, s (default 60)")
    sp.add_argument("--out", default="out/main",
                    help="output folder, exactly (default out/main)")
    sp.set_defaults(func=cmd_main)
    sp = _sub(sub, "validate", "linear vs nonlinear doublets, modal and impulse responses, "
              "envelope sweep",
              "GROUP doublets: thesis Figs 4.11-4.35; modal: Appendix B; envelope: Fig. 4.3 "
              "(trim and modes over 12-25 m/s x 0-1000 m). PNGs, summary.json and "
              "provenance.json go into exactly --out.")
    sp.add_argument("group", choices=("doublets", "modal", "envelope"), metavar="GROUP",
                    help="doublets, modal or envelope")
    _common(sp, json_help="print the summary JSON (with provenance) instead of the table")
    sp.add_argument("--out", default=None,
                    help="output folder, exactly (default out/validate/GROUP)")
    sp.add_argument("--workers", type=int_at_least(1, 64, "processes"), default=2,
                    help="processes for the envelope sweep (default 2)")
    sp.set_defaults(func=cmd_validate)
    sp = _sub(sub, "fly", "fly a scenario TOML (scripts/scenarios/*.toml)",
              "Trims, flies the scenario's autopilot and commands, prints the tracking "
              "metrics; writes flight.csv, flight.png, metrics.json and provenance.json into "
              "exactly --out.")
    sp.add_argument("scenario", help="scenario TOML file")
    sp.add_argument("--out", default=None,
                    help="output folder, exactly (default out/fly/SCENARIO_NAME; '' for "
                         "no files)")
    sp.add_argument("--json", action="store_true",
                    help="print the metrics (with provenance) as one JSON object")
    add_turbulence(sp, True, "the scenario's own seed")
    sp.set_defaults(func=cmd_fly)
    sp = _sub(sub, "build-aircraft", "render j3cub.xml from coefficients.toml",
              "Writes j3cub.xml, README.md (the aircraft README with its coefficient table "
              "re-rendered) and provenance.json into exactly --out; the committed "
              "aircraft/j3cub/ files change only with --install.")
    sp.add_argument("--out", default="runs/aircraft",
                    help="output folder, exactly (default runs/aircraft)")
    sp.add_argument("--install", action="store_true",
                    help="also replace aircraft/j3cub/j3cub.xml and README.md")
    sp.set_defaults(func=cmd_build_aircraft)
    from .tuning_cli import add_tuning_parsers
    add_tuning_parsers(sub)
    from .anfis.cli import add_anfis_parser
    add_anfis_parser(sub)
    from .reproduce import add_reproduce_parser
    add_reproduce_parser(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; exit codes (jsbcub.errors): 0 done, 1 a check found differences,
    2 bad input or an output path that cannot be written (one line on stderr), 3 a flight
    that diverged. No traceback for either."""
    from .errors import EXIT_DIVERGED, EXIT_INPUT, DivergenceError, describe_os_error, one_line
    args = build_parser().parse_args(argv)
    from .trim import TrimError

    def fail(msg: object, code: int = EXIT_INPUT) -> int:
        print(f"jsbcub: {one_line(msg)}", file=sys.stderr)
        return code

    try:
        return args.func(args)
    except TrimError as e:
        return fail(f"trim failed: {e}")
    except DivergenceError as e:
        return fail(e, EXIT_DIVERGED)
    except ValueError as e:              # every InputError, and the library's checks
        return fail(e)
    except KeyError as e:
        return fail(e.args[0] if e.args else e)
    except OSError as e:                 # missing/unreadable inputs, unwritable outputs
        return fail(describe_os_error(e))
    except (MemoryError, RecursionError, OverflowError) as e:
        # sizes are bounded before work starts (jsbcub.schema.LIMITS); this is the net
        return fail(f"input too large to process ({type(e).__name__}: {e}); valid: the "
                    f"limits in jsbcub.schema.LIMITS")


if __name__ == "__main__":
    sys.exit(main())
