"""Command line: `jsbcub trim|linearize|modes|main|validate|fly|build-aircraft|tune|compare|anfis`.

Every command takes --airspeed (m/s, default 15) and --altitude (m, default 150); values are
SI and radians. Without --json a readable table prints our value beside the thesis's.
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


def _common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--airspeed", type=float, default=15.0, help="true airspeed, m/s")
    p.add_argument("--altitude", type=float, default=150.0, help="altitude above MSL, m")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")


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
    print(json.dumps(trim_json(tr), indent=2) if args.json else trim_table(tr))
    return 0


def cmd_linearize(args: argparse.Namespace) -> int:
    from .linearize import linearize
    sim, tr = _trimmed(args)
    lin = linearize(sim, tr)
    if args.json:
        print(json.dumps(lin.to_dict(), indent=2))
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
    print(json.dumps(ma.to_dict(), indent=2) if args.json else modes_table(ma))
    return 0


def cmd_main(args: argparse.Namespace) -> int:
    """Trim, linearize, modes against the thesis, then 60 s of free flight logged."""
    from .flight import fly
    from .io import write_json
    from .linearize import linearize
    from .modes import analyse_modes
    out = Path(args.out)
    sim, tr = _trimmed(args)
    print(f"== trim at {args.airspeed:g} m/s, {args.altitude:g} m ==")
    print(trim_table(tr))
    lin = linearize(sim, tr)
    ma = analyse_modes(lin)
    print("\n== modes ==")
    print(modes_table(ma))
    t0 = time.perf_counter()
    log = fly(sim, args.duration, log_every=6)
    wall = time.perf_counter() - t0
    alt = log.signal("altitude_m")
    vt = log.signal("airspeed_mps")
    summary = {"trim": trim_json(tr), "modes": ma.to_dict(),
               "free_flight": {"duration_s": args.duration, "wall_s": wall,
                               "altitude_dev_m": float(np.max(np.abs(alt - alt[0]))),
                               "airspeed_dev_mps": float(np.max(np.abs(vt - vt[0])))}}
    log.to_csv(out / "free_flight.csv")
    log.plot(out / "free_flight.png", f"Free flight from trim, {args.airspeed:g} m/s, "
             f"{args.altitude:g} m")
    write_json(out / "summary.json", summary)
    ff = summary["free_flight"]
    print(f"\n== {args.duration:g} s free flight from trim (in {wall:.2f} s wall) ==")
    print(f"max |altitude - trim| {ff['altitude_dev_m']:.3f} m, "
          f"max |airspeed - trim| {ff['airspeed_dev_mps']:.4f} m/s")
    print(f"wrote {out / 'free_flight.csv'}, {out / 'free_flight.png'}, "
          f"{out / 'summary.json'}")
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    """Open-loop validation figure groups (thesis sec. 4.3, Appendix B, Fig. 4.3)."""
    from . import reports
    if args.group == "doublets":
        summary = reports.validate_doublets(args.out, args.airspeed, args.altitude)
    elif args.group == "modal":
        summary = reports.validate_modal(args.out, args.airspeed, args.altitude)
    else:
        summary = reports.validate_envelope(args.out, workers=args.workers,
                                            progress=not args.json)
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
        print(f"{len(summary['points'])} points in {summary['wall_s']:.1f} s on "
              f"{summary['workers']} workers; {len(bad)} did not trim")
        for p in bad:
            print(f"  {p['airspeed_mps']:g} m/s, {p['altitude_m']:g} m: {p['reason']}")
    print("wrote " + ", ".join(summary.get("figures", summary.get("files", []))))
    return 0


def cmd_fly(args: argparse.Namespace) -> int:
    """Fly a scenario TOML: CSV log, plot and metrics JSON."""
    from .resources import resolve_scenario
    from .scenario import load_scenario, run_scenario
    sc = load_scenario(resolve_scenario(args.scenario))     # a bare name: a bundled one
    out = Path(args.out) / sc.name if args.out else None
    res = run_scenario(sc, out, turbulence=args.turbulence)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"scenario {sc.name}: {'DIVERGED ' + res.get('error', '') if res['diverged'] else 'ok'}")
    for sig, m in res["metrics"].items():
        print(f"  {sig:<10}" + "  ".join(f"{k} {v:.4g}" if v is not None else f"{k} -"
                                        for k, v in m.items()))
    for sig, d in res.get("decay", {}).items():
        print(f"  decay {sig}: " + ", ".join(f"{k} {v:.4g}" for k, v in d.items()
                                             if v is not None))
    if out:
        print(f"wrote {out}/flight.csv, flight.png, metrics.json")
    return 0


def cmd_build_aircraft(args: argparse.Namespace) -> int:
    from .airframe import AIRCRAFT_DIR, load_airframe, render_aircraft_xml
    from .io import write_text
    a = load_airframe()
    path = write_text(AIRCRAFT_DIR / "j3cub" / "j3cub.xml", render_aircraft_xml(a))
    _update_readme_table(a)
    print(f"wrote {path}")
    return 0


def _update_readme_table(a) -> None:
    from .airframe import AIRCRAFT_DIR, render_coefficient_table
    from .io import write_text
    readme = AIRCRAFT_DIR / "j3cub" / "README.md"
    begin, end = "<!-- coefficients:begin -->", "<!-- coefficients:end -->"
    text = readme.read_text() if readme.exists() else f"{begin}\n{end}\n"
    if begin not in text or end not in text:
        raise ValueError(f"{readme} lacks the markers {begin} ... {end}")
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    write_text(readme, head + begin + "\n" + render_coefficient_table(a) + end + tail)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="jsbcub", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    for name, fn, help_ in (("trim", cmd_trim, "trim the nonlinear model"),
                            ("linearize", cmd_linearize, "linear models at a trim point"),
                            ("modes", cmd_modes, "the five modes against the thesis")):
        sp = sub.add_parser(name, help=help_)
        _common(sp)
        sp.set_defaults(func=fn)
    sp = sub.add_parser("main", help="trim, linearize, modes, then a logged free flight")
    _common(sp)
    sp.add_argument("--duration", type=float, default=60.0, help="free-flight time, s")
    sp.add_argument("--out", default="out/main", help="output folder")
    sp.set_defaults(func=cmd_main)
    sp = sub.add_parser("validate", help="linear vs nonlinear doublets, modal and impulse "
                        "responses, envelope sweep")
    sp.add_argument("group", choices=("doublets", "modal", "envelope"))
    _common(sp)
    sp.add_argument("--out", default="out/validate", help="output folder")
    sp.add_argument("--workers", type=int, default=2, help="processes for the envelope")
    sp.set_defaults(func=cmd_validate)
    sp = sub.add_parser("fly", help="fly a scenario TOML (scripts/scenarios/*.toml)")
    sp.add_argument("scenario", help="scenario TOML file")
    sp.add_argument("--out", default="out/fly", help="output folder ('' for none)")
    sp.add_argument("--json", action="store_true", help="print the metrics JSON")
    sp.add_argument("--turbulence", action="store_true",
                    help="add seeded moderate Dryden turbulence (MIL-F-8785C: W20 = 30 kt)")
    sp.set_defaults(func=cmd_fly)
    sp = sub.add_parser("build-aircraft", help="render j3cub.xml from coefficients.toml")
    sp.set_defaults(func=cmd_build_aircraft)
    from .tuning_cli import add_tuning_parsers
    add_tuning_parsers(sub)
    from .anfis.cli import add_anfis_parser
    add_anfis_parser(sub)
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
