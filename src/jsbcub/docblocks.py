"""Numbers quoted in the READMEs, rendered from the committed artifacts.

A README quotes results only inside generated blocks::

    <!-- generated:NAME -->
    ...rendered by RENDERERS[NAME] from the committed files...
    <!-- /generated:NAME -->

`jsbcub reproduce docs` re-renders every block and diffs the README against the committed
one, so a sentence that says "the fuzzy PID + GA beats our classic PID on pitch" is made by
the same code that reads the comparison table, and changes when the table does.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["RENDERERS", "DOCUMENTS", "render_document", "render_documents"]

#: The documents (relative to the repository root) that hold generated blocks.
DOCUMENTS = ("README.md", "controllers/README.md", "controllers/anfis/README.md")

_BLOCK = re.compile(r"(<!-- generated:(?P<name>[a-z_]+) -->\n)(?P<body>.*?)"
                    r"(<!-- /generated:(?P=name) -->)", re.S)


def _load(root: Path, rel: str) -> Any:
    return json.loads((root / rel).read_text())


def _table(root: Path, loop: str, seed: Any) -> dict[str, dict[str, Any]]:
    for t in _load(root, "controllers/tuned/comparison.json")["tables"]:
        if t["loop"] == loop and ("seeds" in t) == (seed == "mean") and \
                (seed == "mean" or t.get("turbulence_seed") == seed):
            return {r["controller"]: r for r in t["rows"]}
    raise KeyError(f"comparison.json has no {loop} table for {seed}")


def _ordering(root: Path) -> str:
    """Where the thesis's ordering (fuzzy PID + GA best) holds: calm air and the mean of
    the turbulence seeds, against our classic PID, by step ITAE."""
    mean_t = [t for t in _load(root, "controllers/tuned/comparison.json")["tables"]
              if "seeds" in t]
    seeds = mean_t[0]["seeds"] if mean_t else []
    rows = ["| loop | air | fuzzy PID + GA | GA PID | our classic PID | fuzzy PID + GA best of "
            "the three? |", "|---|---|---|---|---|---|"]
    held = {"calm": [], "mean": []}
    for loop in ("pitch", "roll", "yaw"):
        for seed, label in ((None, "calm"), ("mean", f"mean of seeds {seeds[0]}-{seeds[-1]}"
                                             if seeds else "mean")):
            t = _table(root, loop, seed)
            f, g, c = (t[k]["itae"] for k in ("fuzzy_pid_ga", "ga_pid", "classic_pid"))
            best = f < g and f < c
            held["calm" if seed is None else "mean"].append((loop, best))
            rows.append(f"| {loop} | {label} | {f:.3e} | {g:.3e} | {c:.3e} | "
                        f"{'yes' if best else 'no'} |")

    def where(key: str) -> str:
        yes = [lp for lp, b in held[key] if b]
        return ", ".join(yes) if yes else "no loop"
    return ("Step ITAE (0.087 rad step, 4 s, JSBSim at 15 m/s, 150 m) from "
            "`controllers/tuned/comparison.json`:\n\n" + "\n".join(rows) +
            f"\n\nThe thesis's ordering (fuzzy PID + GA best) holds in calm air on "
            f"{where('calm')}, and over the turbulence seeds on {where('mean')}.\n")


def _ga_vs_de(root: Path) -> str:
    d = _load(root, "controllers/tuned/ga_vs_de/pitch_pid_gaot.json")
    return (f"GA (GAOT's mutation mix, pop {d['pop']} x {d['gens']} generations, seed "
            f"{d['seed']}) against scipy's differential evolution at the same "
            f"{d['budget']} evaluations on the pitch PID: best ITAE {d['ga_best_itae']:.5g} "
            f"vs {d['de_best_itae_at_budget']:.5g}, GA/DE = {d['ratio_ga_over_de']:.4f} "
            f"({'within' if d['within_5_percent'] else 'not within'} 5 %; "
            "`controllers/tuned/ga_vs_de/`).\n")


def _tuned(root: Path) -> str:
    rows = ["| file | Kp | Ki | Kd | best ITAE | generations | evaluations |",
            "|---|---|---|---|---|---|---|"]
    for loop in ("pitch", "roll", "yaw"):
        for kind in ("pid", "fuzzy_pid"):
            rel = f"controllers/tuned/{loop}_{kind}.json"
            d = _load(root, rel)
            c = d["controller"]
            rows.append(f"| `tuned/{loop}_{kind}.json` | {c['kp']:.4g} | {c['ki']:.4g} | "
                        f"{c['kd']:.4g} | {d['best_cost']:.4e} | {d['generation']} | "
                        f"{d['evaluations']} |")
    return "\n".join(rows) + "\n"


def _tuned_robust(root: Path) -> str:
    """controllers/tuned/robust/: the GA records tuned on the robust objective (jsbcub tune
    --robust K), with the turbulence seeds and the command that made each."""
    rows = ["| file | Kp | Ki | Kd | best robust cost | generations | evaluations "
            "| Dryden seeds | command |", "|---|---|---|---|---|---|---|---|---|"]
    for loop in ("pitch", "roll", "yaw"):
        for kind in ("fuzzy_pid", "pid"):
            rel = f"controllers/tuned/robust/{loop}_{kind}.json"
            if not (root / rel).is_file():
                rows.append(f"| `tuned/robust/{loop}_{kind}.json` | not generated yet "
                            f"(`jsbcub reproduce --install tune_{loop}_{kind}_robust`) "
                            "| | | | | | | |")
                continue
            d = _load(root, rel)
            c, pv = d["controller"], d["provenance"]
            seeds = ", ".join(str(x) for x in pv.get("turbulence_seeds", []))
            rows.append(f"| `tuned/robust/{loop}_{kind}.json` | {c['kp']:.4g} | "
                        f"{c['ki']:.4g} | {c['kd']:.4g} | {d['best_cost']:.4e} | "
                        f"{d['generation']} | {d['evaluations']} | {seeds} | "
                        f"`{c['source']} --pop {pv['budget']['pop']} --gens "
                        f"{pv['budget']['generations']}` |")
    return "\n".join(rows) + "\n"


def _anfis_rmse(root: Path) -> str:
    from .anfis.control import SPECS
    rows = ["| controller | output | train / check RMSE (rad) | target RMS (rad) |",
            "|---|---|---|---|"]
    for name in SPECS:
        d = _load(root, f"controllers/anfis/{name}.json")
        res = d["provenance"]["results"]
        for i, o in enumerate(d["outputs"]):
            r = res[o["channel"]]
            rows.append(f"| {'`' + name + '`' if i == 0 else ''} | {o['channel']} | "
                        f"{r['train_rmse']:.2g} / {r['check_rmse']:.2g} | "
                        f"{r['target_rms']:.3g} |")
    return ("RMSE of the surface command before saturation, after the final least-squares "
            "pass (`controllers/anfis/*.json`):\n\n" + "\n".join(rows) + "\n")


def _schedule(root: Path) -> str:
    sc = _load(root, "docs/results/scenarios.json")["scenarios"]
    a, b = sc["schedule_envelope"], sc["schedule_envelope_fixed"]
    ca, cb = a["airspeed_step_cost"], b["airspeed_step_cost"]

    def steps(c: dict) -> str:
        return "/".join(f"{s['cost']:.0f}" for s in c["steps"])

    def over(c: dict) -> str:
        return "/".join(f"{s['overshoot_pct']:.1f}" for s in c["steps"])
    better = ca["total"] < cb["total"]
    whole = (a["metrics"]["airspeed"]["itae"], b["metrics"]["airspeed"]["itae"])
    why = " (the fixed, higher-gain loop rejects the level-off better)" \
        if whole[0] > whole[1] else ""
    return (f"Envelope crossing (`schedule_envelope.toml` vs `schedule_envelope_fixed.toml`, "
            f"calm air): airspeed-step requirement cost, scheduled {ca['total']:.0f} vs "
            f"fixed {cb['total']:.0f} (per step {steps(ca)} vs {steps(cb)}, overshoot "
            f"{over(ca)} vs {over(cb)} %): the schedule "
            f"{'beats' if better else 'does not beat'} fixed gains by its stated metric. "
            f"Over the whole flight, level-off included, the airspeed ITAE is "
            f"{whole[0]:.0f} scheduled vs {whole[1]:.0f} fixed"
            f"{why}"
            f" (`docs/results/scenarios.json`).\n")


def _cplx(re_: float, im: float) -> str:
    return f"{re_:.4g}" if abs(im) < 1e-12 else f"{re_:.4g} +/- {abs(im):.4g}i"


def _modes(root: Path) -> str:
    from .modes import THESIS_MODES
    d = _load(root, "docs/results/model.json")
    rows = ["| mode | eigenvalue (ours) | wn rad/s or tau s | zeta | thesis eigenvalue | "
            "thesis wn or tau | thesis zeta |", "|---|---|---|---|---|---|---|"]
    for m in d["modes"]:
        th = THESIS_MODES[m["name"]]
        re_, im = m["eigenvalue"]
        osc = "wn_radps" in th
        ours = f"{m['wn_radps']:.4g}" if osc else f"{m['time_constant_s']:.4g} s"
        thv = f"{th['wn_radps']:.4g}" if osc else f"{th['time_constant_s']:.4g} s"
        rows.append(f"| {m['name']} | {_cplx(re_, im)} | {ours} | "
                    f"{m['zeta']:.3f} | " if osc else f"| {m['name']} | {_cplx(re_, im)} | "
                    f"{ours} | - | ")
        rows[-1] += (f"{_cplx(th['eigenvalue'].real, th['eigenvalue'].imag)} | {thv} | "
                     f"{th['zeta'] if osc else '-'} |")
    tr = d["trim"]
    return ("Trim at 15 m/s, 150 m: alpha "
            f"{tr['alpha_rad']:.4f} rad, throttle {tr['throttle']:.3f}, elevator "
            f"{tr['elevator_rad']:.4f} rad, L/D {tr['lift_n'] / tr['drag_n']:.1f} "
            "(`docs/results/model.json`; thesis values: `docs/thesis.md#trim`).\n\n"
            + "\n".join(rows) + "\n")


_MODE_NAMES = {"short_period": "short period", "phugoid": "phugoid", "roll": "roll",
               "spiral": "spiral", "dutch_roll": "Dutch roll"}


def _integrators(d: dict[str, int]) -> str:
    from .sim import INTEGRATOR_TYPES
    names = {v: k for k, v in INTEGRATOR_TYPES.items()}
    return ", ".join(f"{k.replace('_', ' ')} {names.get(v, v)}" for k, v in d.items())


def _fidelity(root: Path) -> str:
    """The flown-vs-linear table (docs/results/modes_flown.json): each mode's wn or tau and
    zeta, linear and flown at JSBSim's integrators, at jsbcub's default and at 1/960 s; a
    column of the engine-state model where the rows carry it."""
    d = _load(root, "docs/results/modes_flown.json")
    st = d["settings"]
    cols = ("jsbsim_integrators", "default", "default_960hz")
    rows = {k: {r["mode"]: r for r in st[k]["modes"]} for k in cols}
    engine = any(r.get("linear_engine_state") is not None for r in st["default"]["modes"])

    def hz(k: str) -> str:
        return f"1/{1.0 / st[k]['dt_s']:.0f} s"
    head = ["mode", "quantity", "linear"] + (["linear, engine as a state"] if engine else []) + [
        f"flown {hz('jsbsim_integrators')}, JSBSim's integrators",
        f"flown {hz('default')}, jsbcub's default", f"flown {hz('default_960hz')}, default",
        "zeta linear", "zeta flown, JSBSim's", "zeta flown, default",
        f"zeta flown {hz('default_960hz')}"]
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in st["default"]["modes"]:
        m = r["mode"]
        osc = r["quantity"] == "wn_radps"
        unit = "wn rad/s" if osc else "tau s"
        cells = [_MODE_NAMES.get(m, m), unit, f"{r['linear']:.4g}"]
        if engine:
            le = r.get("linear_engine_state")
            cells.append("-" if le is None else f"{le:.4g}")
        cells += [f"{rows[k][m]['flown']:.4g} ({rows[k][m]['difference_pct']:+.2f} %)"
                  for k in cols]
        if osc:
            cells += [f"{r['linear_zeta']:.3f}"] + [f"{rows[k][m]['flown_zeta']:.3f}"
                                                     for k in cols]
        else:
            cells += ["-"] * 4
        out.append("| " + " | ".join(cells) + " |")

    def worst(k: str) -> str:
        rs = st[k]["modes"]
        w = max(rs, key=lambda r: abs(r["difference_pct"]))
        z = max((r for r in rs if r["zeta_difference"] is not None),
                key=lambda r: abs(r["zeta_difference"]))
        return (f"{abs(w['difference_pct']):.2f} % in wn or tau ({_MODE_NAMES[w['mode']]}) "
                f"and {abs(z['zeta_difference']):.3f} in zeta ({_MODE_NAMES[z['mode']]})")
    text = (f"Free responses at {d['airspeed_mps']:g} m/s, {d['altitude_m']:g} m, fitted "
            "(`docs/results/modes_flown.json`; in parentheses the difference from the linear "
            "model's wn or tau):\n\n" + "\n".join(out) + "\n\n"
            "Largest differences: at jsbcub's default "
            f"({_integrators(st['default']['integrators'])}) {worst('default')}; at "
            "JSBSim's own integrators "
            f"({_integrators(st['jsbsim_integrators']['integrators'])}) "
            f"{worst('jsbsim_integrators')}; at {hz('default_960hz')} {worst('default_960hz')}.")
    if engine:
        ph = rows["default"].get("phugoid")
        if ph is not None and ph.get("difference_engine_state_pct") is not None:
            text += (f" Against the engine-state model the flown phugoid differs by "
                     f"{ph['difference_engine_state_pct']:+.2f} %.")
    else:
        text += (" (A column for the engine-state model, linearize(..., engine=\"state\"), "
                 "appears here when the rows carry `linear_engine_state`.)")
    return text + "\n"


_CONDITION_NAMES = {"150m-moderate": "150 m, 15 m/s, moderate",
                    "150m-severe": "150 m, 15 m/s, severe",
                    "600m-moderate": "600 m, 25 m/s, moderate",
                    "600m-severe": "600 m, 25 m/s, severe"}


def _spectra(root: Path) -> str:
    """Band gaps and sigma errors of the turbulence models
    (docs/results/turbulence_spectra.json): per model, condition and component."""
    d = _load(root, "docs/results/turbulence_spectra.json")
    comps = d["components"]
    lo, hi = d["band_radps"]
    out = ["| model | condition | " + " | ".join(c.split("_")[0] for c in comps) + " |",
           "|---|---|" + "---|" * len(comps)]
    worst_gap = (0.0, "", "", "")
    worst_sig = (0.0, "", "", "")
    alias = []
    split = d["records"][0]["bands_radps"][1]
    lines: list[tuple[str, str, str]] = []      # (model, condition, cells)
    for r in d["results"]:
        name = "von Karman" if r["model"] == "von_karman" else r["model"].capitalize()
        cond = _CONDITION_NAMES.get(r["condition"], r["condition"])
        cells = []
        for c in comps:
            x = r["components"][c]
            cells.append(f"{x['max_band_gap_db']:+.2f} / {x['sigma_error_pct']:+.1f}")
            where = (name, cond, c)
            if abs(x["max_band_gap_db"]) > abs(worst_gap[0]):
                worst_gap = (x["max_band_gap_db"], *where)
            if abs(x["sigma_error_pct"]) > abs(worst_sig[0]):
                worst_sig = (x["sigma_error_pct"], *where)
            alias.append((min(x["band_direct_share"]), c))
        row = " | ".join(cells)
        # moderate and severe differ only by the intensities: with one seed the normalised
        # results agree, shown once when they print the same
        if lines and lines[-1][0] == name and lines[-1][2] == row and \
                lines[-1][1].rsplit(", ", 1)[0] == cond.rsplit(", ", 1)[0]:
            lines[-1] = (name, f"{lines[-1][1]} and {cond.rsplit(', ', 1)[1]}", row)
        else:
            lines.append((name, cond, row))
    out += [f"| {n} | {c} | {row} |" for n, c, row in lines]
    low = min(alias)
    low_comps = sorted({c.split("_")[0] for s, c in alias if s < 0.5})
    text = ("Each cell: the gap of the octave band (over "
            f"{lo:g}-{hi:g} rad/s) whose Welch average is furthest from the analytic "
            "spectrum, dB / the error of sigma, % "
            f"(`docs/results/turbulence_spectra.json`, seed {d['seed']}):"
            "\n\n" + "\n".join(out) + "\n\n"
            f"Largest band gap {worst_gap[0]:+.2f} dB ({worst_gap[1]}, {worst_gap[2]}, "
            f"{worst_gap[3].split('_')[0]}); largest sigma error {worst_sig[0]:+.1f} % "
            f"({worst_sig[1]}, {worst_sig[2]}, {worst_sig[3].split('_')[0]}).")
    if low_comps:
        text += (f" Below {split:g} rad/s the record is sampled at "
                 f"{d['records'][0]['dt_s']:g} s, and for {', '.join(low_comps)} most of the "
                 "analytic side there is power aliased from above the Nyquist frequency (the "
                 f"band's own frequencies are as little as {100.0 * low[0]:.0f} % of it, "
                 f"{low[1].split('_')[0]}): those bands check the folded power more than "
                 "the low-frequency spectrum.")
    return text + "\n"


def _flying_qualities(root: Path) -> str:
    """MIL-F-8785C levels of the airframe and of each classical design (one row each), on
    j3cub, then on the geometry twin with the design adapted to it."""
    text = _flying_qualities_of(root, "docs/results/flying_qualities.json")
    twin = "docs/results/flying_qualities_j3cub_geometry.json"
    if (root / twin).is_file():
        text += "\n" + _flying_qualities_of(root, twin)
    return text


def _flying_qualities_of(root: Path, rel: str) -> str:
    d = _load(root, rel)
    cols = ("short_period", "phugoid", "roll", "spiral", "dutch_roll")

    def cell(m: dict[str, Any] | None) -> str:
        if m is None:
            return "-"
        if m["name"] == "short_period":
            return (f"{m['wn_radps']:.3g} / {m['zeta']:.3g}, CAP {m['cap']:.3g} "
                    f"(**{m['level']}**)")
        if m["name"] in ("phugoid", "dutch_roll"):
            return f"{m['wn_radps']:.3g} / {m['zeta']:.3g} (**{m['level']}**)"
        if m["name"] == "roll":
            return f"tau {m['time_constant_s']:.3g} s (**{m['level']}**)"
        t2 = m.get("time_to_double_s")
        return (f"T2 {t2:.3g} s" if t2 is not None else "stable") + f" (**{m['level']}**)"

    rows = ["| | short period wn / zeta, CAP | phugoid wn / zeta | roll | spiral | "
            "Dutch roll wn / zeta | worst |", "|---|---|---|---|---|---|---|"]
    for label, modes, lvl in [("airframe (open loop)", d["modes"], d["level"])] + [
            (f"`{g['loop']}`", g["modes"], g["level"]) for g in d["designs"]]:
        by = {m["name"]: m for m in modes}
        rows.append(f"| {label} | " + " | ".join(cell(by.get(c)) for c in cols) +
                    f" | {lvl} |")
    l1 = [g["loop"] for g in d["designs"] if g["level"] == 1]
    cmd = "jsbcub flying-qualities" + ("" if d["aircraft"] == "j3cub"
                                       else f" --aircraft {d['aircraft']}")
    return (f"MIL-F-8785C Class I, Category {d['category']}, at "
            f"{d['trim']['airspeed_mps']:g} m/s, {d['trim']['altitude_m']:g} m "
            f"(`{d['aircraft']}`, the designs of `{d['gains']}`; n/alpha "
            f"{d['n_alpha_g_per_rad']:.3g} g/rad; wn in rad/s; level in bold, 4 = worse than "
            f"Level 3; `{rel}`, `{cmd}`):\n\n" + "\n".join(rows) +
            f"\n\nDesigns with every judged mode at Level 1: "
            f"{', '.join(f'`{n}`' for n in l1) if l1 else 'none'}.\n")


def _gym_returns(root: Path) -> str:
    """The returns examples/gym_cub.py prints (docs/results/gym_returns.json)."""
    d = _load(root, "docs/results/gym_returns.json")
    rows = ["| air | random policy | classic PID |", "|---|---|---|"]
    for key, label in (("calm", "calm"), ("dryden", "moderate Dryden (`--turbulence`)")):
        rows.append(f"| {label} | {d[key]['random']:.2f} | {d[key]['classic_pid']:.2f} |")
    return ("Returns of one episode, seed 1 (`docs/results/gym_returns.json`):\n\n" +
            "\n".join(rows) + "\n")


def _twins(root: Path) -> str:
    """The thesis, the calibrated model and the geometry twin side by side
    (docs/results/aircraft_twins.json, jsbcub.twins)."""
    from .twins import twins_markdown
    return ("From `docs/results/aircraft_twins.json` (`jsbcub aircraft-compare`).\n\n"
            + twins_markdown(_load(root, "docs/results/aircraft_twins.json")))


def _robustness(root: Path) -> str:
    """The comparison loops in Monte Carlo on both aircraft (docs/results/robustness.json,
    scripts/robustness_stats.py): per aircraft a table loop x controller of p_meet [Wilson
    95 %] of each requirement, the diverged fraction and the calm-air flight, then the
    paired ITAE verdict per loop."""
    rel = "docs/results/robustness.json"
    if not (root / rel).is_file():
        return (f"Not generated yet: `{rel}` comes from `jsbcub reproduce --install "
                "robustness` (`scripts/robustness_stats.py`).\n")
    d = _load(root, rel)

    def ci(r: dict[str, Any]) -> str:
        return f"{r['p_meet']:.2f} [{r['ci95'][0]:.2f}, {r['ci95'][1]:.2f}]"

    def pair(p: dict[str, Any] | None) -> str:
        if not p or p.get("ci95") is None:
            return "no pairs"
        return (f"{p['mean_diff']:.3g} [{p['ci95'][0]:.3g}, {p['ci95'][1]:.3g}] "
                f"(n {p['n']}): **{p['verdict']}**")

    limits = "; ".join(
        f"{lp}: " + ", ".join(f"{r['name']} <= {r['max']:g}"
                              f"{' s' if 'settling' in r['name'] else ' %'}" for r in reqs)
        for lp, reqs in d["requirements"].items())
    unc = d["uncertainty"] if isinstance(d["uncertainty"], dict) else {
        ac: d["uncertainty"] for ac in d["aircraft"]}
    modes = ", ".join(f"`{ac}` {m}" for ac, m in unc.items())
    text = (f"{d['samples']} samples per loop and aircraft (seed {d['seed']}; sample i: a "
            "moderate Dryden seed and the parameter draw of `jsbcub.uncertainty`, every "
            "controller on the same samples; `jsbcub montecarlo compare:LOOP --uncertainty "
            f"MODE`: {modes}; the twin's coefficient ranges are j3cub's widened, so its "
            f"samples keep its own derivatives). Step requirements: {limits}. Each cell: "
            "p_meet [Wilson 95 %]; "
            "\"calm\": today's single calm-air flight (`jsbcub compare LOOP`) meets both "
            f"(`{rel}`, `scripts/robustness_stats.py`).\n")
    for ac, acd in d["aircraft"].items():
        names = [r["name"] for r in next(iter(d["requirements"].values()))]
        rows = [f"| loop | controller | {' | '.join(names)} | all | diverged | calm |",
                "|---|---|" + "---|" * (len(names) + 3)]
        verdicts = []
        for lp, cell in acd["loops"].items():
            for i, (c, v) in enumerate(cell["controllers"].items()):
                calm = v.get("calm_air")
                ok = "-" if calm is None else ("yes" if all(calm["requirements"].values())
                                               else "no")
                rows.append(f"| {lp if i == 0 else ''} | `{c}` | " +
                            " | ".join(ci(v["requirements"][n]) for n in names) +
                            f" | {ci(v['all_requirements'])} | {v['diverged_fraction']:.3f} "
                            f"| {ok} |")
            verdicts.append(f"{lp}: {pair(cell.get('paired'))}")
            for p in cell.get("paired_extra", []):
                verdicts.append(f"{lp}, `{p['a']}` - `{p['b']}`: {pair(p)}")
        text += f"\n**`{ac}`**\n\n" + "\n".join(rows) + "\n"
        if all("tuned_vs_classic" in cell for cell in acd["loops"].values()):
            text += _four_way(acd["loops"])
        else:
            text += ("\nPaired step ITAE, `fuzzy_pid_ga` minus `classic_pid` (mean "
                     "[bootstrap 95 %]): " + "; ".join(verdicts) + ".\n")
    return text


def _robustness_scenarios(root: Path) -> str:
    """The chapter-5 scenarios in Monte Carlo on both aircraft
    (docs/results/robustness_scenarios.json, scripts/scenario_robustness.py): per aircraft a
    table scenario x (each requirement's p_meet, all, diverged, nominal), then per aircraft
    which scenarios fail, nominal and in Monte Carlo, and by which metric."""
    rel = "docs/results/robustness_scenarios.json"
    if not (root / rel).is_file():
        return (f"Not generated yet: `{rel}` comes from `jsbcub reproduce --install "
                "robustness_scenarios` (`scripts/scenario_robustness.py`).\n")
    from .montecarlo import requirement_bound as bound
    from .montecarlo import requirement_unit as unit
    d = _load(root, rel)

    def num(v: float | None, metric: str) -> str:
        return "none" if v is None else f"{v:.3g}{unit(metric)}"

    unc = ", ".join(f"`{ac}` {m}" for ac, m in d["uncertainty"].items())
    reqs = "; ".join(f"{n}: " + ", ".join(f"{r['name']} (`{r['metric']}` {bound(r)})"
                                          for r in rs)
                     for n, rs in d["requirements"].items())
    text = (f"{d['samples']} samples per scenario and aircraft (seed {d['seed']}; "
            f"`jsbcub montecarlo SCENARIO --aircraft A --uncertainty MODE`: {unc}). "
            f"Requirements (`jsbcub.montecarlo.DEFAULT_REQUIREMENTS`, from "
            f"`controllers/classical.json`): {reqs}. Each cell: p_meet [Wilson 95 %] of the "
            "scenario's requirements in order; \"nominal\": the single calm-air flight with "
            "nominal parameters on that aircraft meets all of them (on `j3cub` the flight "
            "of `docs/results/scenarios.json`). A 2 % settling band is rarely held in "
            "moderate turbulence, so settling requirements are seldom met in the samples "
            f"(`{rel}`, `scripts/scenario_robustness.py`).\n")
    for ac, acd in d["aircraft"].items():
        rows = ["| scenario | requirements: p_meet [95 %] | all | diverged | nominal |",
                "|---|---|---|---|---|"]
        for n, c in acd["scenarios"].items():
            cells = "; ".join(f"{k} {v['p_meet']:.2f} [{v['ci95'][0]:.2f}, "
                              f"{v['ci95'][1]:.2f}]" for k, v in c["requirements"].items())
            a = c["all_requirements"]
            rows.append(f"| {n} | {cells} | {a['p_meet']:.2f} [{a['ci95'][0]:.2f}, "
                        f"{a['ci95'][1]:.2f}] | {c['diverged_fraction']:.3f} | "
                        f"{'yes' if c['nominal']['all_requirements'] else 'no'} |")
        sc = acd["scenarios"]
        nom = "; ".join(
            f"{n} (" + ", ".join(f"`{m['metric']}` {num(m['value'], m['metric'])}, "
                                 f"required {m['bound']}"
                                 for m in sc[n]["why"]["nominal_missed"]) + ")"
            for n in acd["fails"]["nominal"]) or "none"
        mc = "; ".join(
            f"{n} (all {sc[n]['all_requirements']['p_meet']:.2f}; least met "
            f"{w['requirement']} {w['p_meet']:.2f}: median `{w['metric']}` "
            f"{num(w['median'], w['metric'])}, required {w['bound']}"
            + (f"; no value in {w['missing']} of {sc[n]['samples']} samples"
               if w["missing"] else "") + ")"
            for n in acd["fails"]["montecarlo"] for w in (sc[n]["why"]["least_met"],)) \
            or "none"
        text += (f"\n**`{ac}`** ({acd['uncertainty']})\n\n" + "\n".join(rows)
                 + f"\n\n`{ac}` fails nominally: {nom}. All requirements met in fewer than "
                 f"{d['fails_below']:.0%} of the samples: {mc}.\n")
    return text


def _twin_autopilot(root: Path) -> str:
    """The chapter-5 scenarios' nominal flights on the twin with j3cub's autopilot and with the
    one adapted to the twin, beside j3cub (docs/results/twin_autopilot.json): a table of each
    requirement's value and verdict per flight, then what each flight meets and misses."""
    rel = "docs/results/twin_autopilot.json"
    d = _load(root, rel)
    names = {"j3cub/classical": "`j3cub`, its autopilot",
             "j3cub_geometry/classical": "twin, j3cub's autopilot",
             "j3cub_geometry/classical_j3cub_geometry": "twin, adapted autopilot"}
    flights = d["flights"]
    rows = ["| scenario | requirement | " + " | ".join(names.get(f, f) for f in flights) + " |",
            "|---|---|" + "---|" * len(flights)]

    def cell(r: dict[str, Any]) -> str:
        v = "none" if r["value"] is None else f"{r['value']:.3g}"
        return f"{v} {'meets' if r['met'] else '**misses**'}"
    for n, sc in d["scenarios"].items():
        first = sc[flights[0]]["requirements"]
        for i, r in enumerate(first):
            rows.append(f"| {n} | `{r['metric']}` {r['bound']} | "
                        + " | ".join(cell(sc[f]["requirements"][i]) for f in flights) + " |")
    lines = []
    for f in flights:
        s = d["summary"][f]
        miss = "; ".join(f"{n} ({', '.join(r['name'] for r in rs)})"
                         for n, rs in s["misses"].items()) or "none"
        lines.append(f"* {names.get(f, f)}: meets every requirement in {len(s['meets'])} of "
                     f"{len(d['scenarios'])} scenarios; misses {miss}.")
    return ("Nominal calm-air flights (`scripts/twin_autopilot.py`, `" + rel + "`; the "
            "requirements of `jsbcub.montecarlo.DEFAULT_REQUIREMENTS`; \"none\": the "
            "signal never settles into its 2 % band):\n\n" + "\n".join(rows) + "\n\n"
            + "\n".join(lines) + "\n")


def _four_way(loops: dict[str, Any]) -> str:
    """robustness.json's four-way comparison of one aircraft: each GA-tuned controller (the
    calm-air and the robust objective's fuzzy PID and PID) minus classic_pid."""
    rows = ["| loop | GA-tuned | objective | minus `classic_pid`, step ITAE [bootstrap 95 %]"
            " | n | beats `classic_pid` |", "|---|---|---|---|---|---|"]
    wins: dict[str, list[str]] = {}
    for lp, cell in loops.items():
        tv = cell["tuned_vs_classic"]
        for i, (t, p) in enumerate((t, p) for t, p in tv.items() if t != "not_flown"):
            wins.setdefault(t, [])
            if p["beats_classic_pid"]:
                wins[t].append(lp)
            d = ("no pairs" if p.get("ci95") is None else
                 f"{p['mean_diff']:.3g} [{p['ci95'][0]:.3g}, {p['ci95'][1]:.3g}]")
            beats = "**yes**" if p["beats_classic_pid"] else f"no: {p['verdict']}"
            rows.append(f"| {lp if i == 0 else ''} | `{t}` | {p['objective']} | {d} | "
                        f"{p['n']} | {beats} |")
        if tv.get("not_flown"):
            rows.append(f"| {lp} | not flown: "
                        + ", ".join(f"`{t}`" for t in tv["not_flown"]) + " | | | | |")
    summary = "; ".join(f"`{t}`: " + (", ".join(v) if v else "no loop")
                        for t, v in wins.items())
    return ("\nThe four-way comparison on the samples (paired step ITAE, each GA-tuned "
            "controller minus `classic_pid`; it beats `classic_pid` only when the whole "
            "interval lies below zero):\n\n" + "\n".join(rows)
            + f"\n\nBeats `classic_pid` with a 95 % interval below zero: {summary}.\n")


RENDERERS: dict[str, Callable[[Path], str]] = {
    "robustness": _robustness,
    "robustness_scenarios": _robustness_scenarios,
    "twin_autopilot": _twin_autopilot,
    "twins": _twins,
    "ordering": _ordering,
    "ga_vs_de": _ga_vs_de,
    "tuned": _tuned,
    "tuned_robust": _tuned_robust,
    "anfis_rmse": _anfis_rmse,
    "schedule": _schedule,
    "modes": _modes,
    "fidelity": _fidelity,
    "spectra": _spectra,
    "flying_qualities": _flying_qualities,
    "gym_returns": _gym_returns,
}


def render_document(text: str, root: Path, where: str = "<text>") -> str:
    """`text` with every generated block re-rendered from the artifacts under `root`."""
    def sub(m: re.Match[str]) -> str:
        name = m.group("name")
        if name not in RENDERERS:
            from .errors import InputError
            raise InputError(f"{where}: generated block {name!r}: no renderer; valid: "
                             f"{', '.join(RENDERERS)}")
        return m.group(1) + RENDERERS[name](root) + m.group(4)
    return _BLOCK.sub(sub, text)


def render_documents(out: Path, root: Path) -> None:
    """Write every document of :data:`DOCUMENTS`, re-rendered, under `out` (same relative
    paths); the reproduce target `docs` compares them with the committed ones."""
    from .io import write_text
    for rel in DOCUMENTS:
        src = root / rel
        write_text(out / rel, render_document(src.read_text(), root, rel))
