"""`jsbcub flying-qualities`: MIL-F-8785C Class I levels of the airframe and of every
chapter-5 classical design (controllers/classical.json) closed on its linear model
(jsbcub.flying_qualities: the criteria, their sources and how closed-loop modes are found)."""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
from typing import Any

from .args import add_aircraft, add_trim_point, aircraft_of, command_provenance, subcommand

__all__ = ["DESIGNS", "flying_qualities_report", "quality_table", "cmd_flying_qualities",
           "add_parsers"]

#: The chapter-5 designs of scripts/design_classical.py: loop -> (the loops its design flew,
#: outer to inner, as jsbcub.loops names them; the axis whose modes its criteria judge).
DESIGNS: dict[str, tuple[tuple[str, ...], str]] = {
    "pitch_rate_damper": (("pitch_rate_damper",), "longitudinal"),
    "pitch_attitude_pi": (("pitch_attitude_pi",), "longitudinal"),
    "pitch_attitude_pid": (("pitch_attitude_pid",), "longitudinal"),
    "airspeed_hold": (("pitch_attitude_pid", "airspeed_hold"), "longitudinal"),
    "altitude_hold": (("altitude_hold", "pitch_attitude_pid", "airspeed_hold"),
                      "longitudinal"),
    "flight_path_hold": (("flight_path_hold", "pitch_attitude_pid", "airspeed_hold"),
                         "longitudinal"),
    "altitude_hold_throttle": (("airspeed_pitch_hold", "pitch_attitude_pid",
                                "altitude_hold_throttle"), "longitudinal"),
    "yaw_damper_static": (("yaw_damper_static",), "lateral"),
    "yaw_damper": (("yaw_damper",), "lateral"),
    "roll_attitude": (("roll_attitude", "yaw_damper"), "lateral"),
    "heading_hold": (("heading_hold", "roll_attitude", "sideslip_hold", "yaw_damper",
                      "altitude_hold", "pitch_attitude_pid", "airspeed_hold"), "both"),
}

_CRITERIA = {
    "longitudinal": "short period: wn^2/(n/alpha) and wn (3.2.2.1.1, Figs. 5-7), zeta (Table "
                    "IV); phugoid: zeta, T2 (3.2.1.2)",
    "lateral": "roll: tau_R (Table V); spiral: T2 (Table VII); Dutch roll: zeta, zeta wn, wn "
               "(Table VI)",
}
_CRITERIA["both"] = _CRITERIA["longitudinal"] + "; " + _CRITERIA["lateral"]


def _clean(x: Any) -> Any:
    """JSON-ready: numpy scalars as Python numbers, non-finite floats as None."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return [_clean(v) for v in x]
    if hasattr(x, "item") and not isinstance(x, str):
        x = x.item()
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def flying_qualities_report(aircraft: str = "j3cub", category: str = "B",
                            airspeed: float = 15.0, altitude: float = 150.0,
                            gains: str = "classical") -> dict[str, Any]:
    """The open-loop modes and every design of :data:`DESIGNS` (gain set `gains`) judged by
    MIL-F-8785C Class I, Category `category`, at the trim point (the JSON of
    `jsbcub flying-qualities --json`, without provenance)."""
    from .. import flying_qualities as fq
    from ..linearize import linearize
    from ..loops import build_autopilot
    from ..modes import analyse_modes
    from ..sim import Simulator
    from ..trim import trim
    cat = fq.check_category(category)
    sim = Simulator(aircraft=aircraft)
    tr = trim(sim, airspeed=airspeed, altitude=altitude)
    lin = linearize(sim, tr)
    ma = analyse_modes(lin)
    modes = fq.evaluate_open_loop(lin, tr, ma, cat)
    designs = []
    for loop, (names, axis) in DESIGNS.items():
        ap = build_autopilot(list(names), gains, tr)
        d = fq.evaluate_design(lin, tr, ma, ap, cat, axis)
        designs.append({"loop": loop, "loops": list(names), "axis": axis,
                        "criteria": _CRITERIA[axis], **d})
    return _clean({
        "aircraft": aircraft, "category": cat, "class": "I",
        "trim": {"airspeed_mps": tr.airspeed_mps, "altitude_m": tr.altitude_m},
        "n_alpha_g_per_rad": fq.n_alpha(lin, tr),
        "modes": modes, "level": max(m["level"] for m in modes),
        "gains": f"controllers/{gains}.json",
        "closed_loop_model": {"servo": f"{fq.SERVO_BANDWIDTH:g}/(s+{fq.SERVO_BANDWIDTH:g})",
                              "engine_tau_s": fq.ENGINE_TAU_S},
        "designs": designs,
        "criteria": {"source": "MIL-F-8785C (5 Nov 1980), Class I",
                     "short_period_cap": fq.SP_CAP[cat], "short_period_wn_min": fq.SP_WN_MIN[cat],
                     "short_period_zeta": fq.SP_ZETA[cat],
                     "phugoid_zeta_min": list(fq.PHUGOID),
                     "phugoid_t2_min_s": fq.PHUGOID_T2_MIN_S,
                     "dutch_roll_zeta_zetawn_wn_min": fq.DUTCH_ROLL[cat],
                     "dutch_roll_phi_beta_factor": list(fq.DUTCH_ROLL_PHI_BETA),
                     "roll_tau_max_s": fq.ROLL_TAU_MAX[cat],
                     "spiral_t2_min_s": fq.SPIRAL_T2_MIN[cat]},
    })


def _criterion(m: dict[str, Any]) -> str:
    name = m["name"]
    if name == "short_period":
        return (f"CAP {m['cap']:.3g} (L{m['level_frequency']}), zeta L{m['level_damping']}")
    if name == "dutch_roll":
        return f"zeta*wn {m['zeta_wn_radps']:.3g}"
    if name == "roll":
        return f"tau {m['time_constant_s']:.3g} s"
    if name in ("spiral", "phugoid"):
        t2 = m.get("time_to_double_s")
        if name == "spiral" and t2 is None:
            tc = m.get("time_constant_s")
            return "stable" + (f", tau {tc:.3g} s" if tc is not None else "")
        return f"T2 {t2:.3g} s" if t2 is not None else "stable"
    return ""


def quality_table(rep: dict[str, Any]) -> str:
    """The report as a text table: one row per mode, open loop first, then each design."""
    out = [f"MIL-F-8785C Class I, Category {rep['category']}: {rep['aircraft']} at "
           f"{rep['trim']['airspeed_mps']:g} m/s, {rep['trim']['altitude_m']:g} m; n/alpha "
           f"{rep['n_alpha_g_per_rad']:.4g} g/rad",
           f"{'design':<24}{'mode':<14}{'wn rad/s':>10}{'zeta':>8}  {'criterion':<30}"
           f"{'level':>5}"]

    def rows(label: str, modes: list[dict[str, Any]]) -> None:
        for i, m in enumerate(modes):
            out.append(f"{label if i == 0 else '':<24}{m['name']:<14}{m['wn_radps']:>10.4g}"
                       f"{m['zeta']:>8.3f}  {_criterion(m):<30}{m['level']:>5}")
    rows("open loop", rep["modes"])
    for d in rep["designs"]:
        rows(d["loop"], d["modes"])
    out.append("level 4: worse than Level 3. Criteria: jsbcub.flying_qualities "
               "(MIL-F-8785C 3.2.1.2, 3.2.2.1, 3.3.1, Figs. 5-7, Tables IV-VII)")
    return "\n".join(out)


def _category(text: str) -> str:
    c = text.strip().upper()
    if c not in ("A", "B", "C"):
        raise argparse.ArgumentTypeError(f"{text!r}: valid: A (rapid manoeuvring, precision "
                                         f"tracking), B (cruise, the default), C (terminal)")
    return c


def cmd_flying_qualities(args: argparse.Namespace) -> int:
    """The report as a table (or --json); with --out, exactly DIR/flying_qualities.json."""
    from ..io import check_out_dir, write_json
    out = check_out_dir(args.out) if args.out is not None else None
    from ..loops import classical_gains_for
    aircraft = aircraft_of(args)
    gains = args.gains or classical_gains_for(aircraft)
    rep = flying_qualities_report(aircraft, args.category, args.airspeed, args.altitude,
                                  gains)
    doc = rep | {"provenance": command_provenance(args)}
    if out is not None:
        write_json(Path(out) / "flying_qualities.json", doc)
    if args.json:
        print(json.dumps(doc, indent=2, allow_nan=False))
    else:
        print(quality_table(rep))
        if out is not None:
            print(f"wrote {Path(out) / 'flying_qualities.json'}")
    return 0


def add_parsers(sub: Any) -> None:
    """Register `flying-qualities` on the jsbcub subcommand parser."""
    sp = subcommand(sub, "flying-qualities", "MIL-F-8785C Class I levels, open loop and with "
                    "each classical design closed",
                    "Short period (wn against n/alpha, zeta), phugoid, Dutch roll, roll and "
                    "spiral of the airframe and of every chapter-5 design of "
                    "controllers/classical.json on the linear model with the servos")
    add_trim_point(sp)
    add_aircraft(sp)
    from ..schema import GAIN_SETS
    sp.add_argument("--gains", default=None, choices=GAIN_SETS,
                    help="the designs judged (default: the aircraft's own classical design, "
                         "classical for j3cub, classical_j3cub_geometry for the twin)")
    sp.add_argument("--category", type=_category, default="B",
                    help="flight phase category: A, B (cruise, default) or C")
    sp.add_argument("--out", default=None, metavar="DIR",
                    help="also write DIR/flying_qualities.json (nothing is written without)")
    sp.set_defaults(func=cmd_flying_qualities)
