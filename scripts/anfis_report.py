"""ANFIS controllers report (thesis chapter 7): train (or load) the four controllers, tabulate
their training and checking RMSE beside the thesis's, and fly each, with its classical
teacher for comparison, inside and outside its training conditions.

Inside: the training trim (15 m/s, 150 m), calm and in moderate Dryden turbulence of a seed
never used in training (training seeds are >= 100000, these are 7 and 11). Outside: trims
at 20 m/s and at 600 m, calm and in turbulence (at 600 m, above the low-altitude model,
its 1000 ft intensity with the 1750 ft scale length). Manoeuvres: pitch step of 0.087 rad and
+/-0.087 rad (5 deg) doublet for the pitch controller; 20 deg bank step, +/-10 deg bank
doublet and a 90 deg heading step (heading hold outside) for the lateral ones.
Writes the report JSON atomically (default runs/anfis_report/report.json; --install: the
committed controllers/anfis/report.json).

Usage: python scripts/anfis_report.py [--train] [--epochs 30] [--seed 1] [--out DIR | --install]
BLAS threads are pinned to 1 before numpy loads (least squares ~4x faster on a shared
2-core machine).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import json  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from jsbcub.anfis.control import (  # noqa: E402
    MODELS_DIR,
    SPECS,
    THESIS_RMSE,
)
from jsbcub.anfis.data import Dataset  # noqa: E402
from jsbcub.anfis.train import scenario_dict, train_controller  # noqa: E402
from jsbcub.io import write_json  # noqa: E402
from jsbcub.provenance import provenance  # noqa: E402
from jsbcub.scenario import parse_scenario, run_scenario  # noqa: E402
from jsbcub.scriptargs import artifact_path, script_parser  # noqa: E402

ARTIFACT = "controllers/anfis"

EVAL_SEEDS = (7, 11)
CONDITIONS = {   # name: (airspeed m/s, altitude m, turbulence seed, inside training?)
    "15mps_150m": (15.0, 150.0, None, True),
    "15mps_150m_turb7": (15.0, 150.0, 7, True),
    "20mps_150m": (20.0, 150.0, None, False),
    "15mps_600m": (15.0, 600.0, None, False),
    "20mps_150m_turb11": (20.0, 150.0, 11, False),
    "15mps_600m_turb11": (15.0, 600.0, 11, False),
}
MANOEUVRES = {"longitudinal": ("pitch_step", "pitch_doublet"),
              "lateral": ("bank_step", "bank_doublet", "heading_step")}


def model_rows(name: str, train: bool, epochs: int, seed: int, models_dir: Path
               ) -> list[dict]:
    path = models_dir / f"{name}.json"
    if train or not path.is_file():
        print(f"training {name} ...", flush=True)
        train_controller(name, epochs=epochs, seed=seed, directory=models_dir)
    doc = json.loads(path.read_text())
    prov = doc["provenance"]
    rows = []
    for o in doc["outputs"]:
        r = prov["results"][o["channel"]]
        rows.append({"model": name, "output": o["channel"], "inputs": o["inputs"],
                     "outer_integral": None if o["outer_integral"] is None
                     else o["outer_integral"]["input"],
                     "n_train": r["n_train"], "n_check": r["n_check"],
                     "train_rmse": r["train_rmse"], "check_rmse": r["check_rmse"],
                     "target_rms": r["target_rms"],
                     "thesis_rmse": THESIS_RMSE[SPECS[name].axis],
                     "epochs": prov["epochs"], "seed": prov["seed"],
                     "data_sha256": prov["data_sha256"]})
    return rows


def check_unseen_seeds() -> None:
    for name in SPECS:
        ds = Dataset.load(MODELS_DIR / "data" / f"{name}.npz")
        used = {f["turbulence"]["seed"] for f in ds.provenance["flights"] if f["turbulence"]}
        clash = used & set(EVAL_SEEDS)
        if clash:
            raise SystemExit(f"evaluation seeds {sorted(clash)} were used in training {name}")


def fly(name: str, kind: str, cond: str, teacher: bool) -> dict:
    v, h, seed, _ = CONDITIONS[cond]
    sc = parse_scenario(scenario_dict(name, kind, airspeed_mps=v, altitude_m=h,
                                      turbulence_seed=seed, teacher=teacher))
    r = run_scenario(sc, on_divergence="report")   # a survey: a divergence is a result
    out = {"diverged": r["diverged"], "max_abs_beta_deg": r.get("max_abs_beta_deg"),
           "max_alpha_deg": r.get("max_alpha_deg"), "metrics": r["metrics"],
           "loops": sc.loops}
    if r["diverged"]:
        out["error"] = r.get("error")
    return out


def fmt(x: float | None, spec: str = ".3g") -> str:
    return "-" if x is None else format(x, spec)


def main() -> None:
    ap = script_parser(__doc__, artifact=ARTIFACT + "/report.json",
                       default_out="runs/anfis_report")
    ap.add_argument("--train", action="store_true",
                    help="retrain the models (into controllers/anfis/ only with --install; "
                         "else under --out) even if they exist")
    ap.add_argument("--epochs", type=int, default=30, help="epochs when training (30)")
    ap.add_argument("--seed", type=int, default=1, help="data seed when training (1)")
    args = ap.parse_args()
    out = artifact_path(args, ARTIFACT) if args.install else Path(args.out)
    t0 = time.perf_counter()

    models_dir = MODELS_DIR if (args.install or not args.train) else out / "models"
    models = [row for n in SPECS
              for row in model_rows(n, args.train, args.epochs, args.seed, models_dir)]
    check_unseen_seeds()
    print("\nANFIS controllers: 3 inputs x 3 Gaussian MFs = 27 rules per output, first order")
    print(f"{'model':<23}{'output':<9}{'inputs':<34}{'n_train':>8}{'n_check':>8}"
          f"{'train RMSE':>11}{'check RMSE':>11}{'target RMS':>11}{'thesis RMSE':>12}")
    for r in models:
        ins = ", ".join(r["inputs"]) + (" +I" if r["outer_integral"] else "")
        print(f"{r['model']:<23}{r['output']:<9}{ins:<34}{r['n_train']:>8}{r['n_check']:>8}"
              f"{r['train_rmse']:>11.3g}{r['check_rmse']:>11.3g}{r['target_rms']:>11.3g}"
              f"{r['thesis_rmse']:>12.3g}")
    print("(RMSE of the surface command, rad, before saturation; +I: outer sideslip "
          "integrator; the thesis does not state its RMSE units)")

    flights = []
    print(f"\n{'controller':<23}{'manoeuvre':<14}{'condition':<19}{'in?':<4}{'signal':<8}"
          f"{'Ts s':>7}{'Mp %':>7}{'RMS':>8}  |{'Ts s':>7}{'Mp %':>7}{'RMS':>8}"
          f"  {'beta max deg A/T':>17}")
    print(f"{'':<68}ANFIS{'':<18}| teacher")
    for name, spec in SPECS.items():
        for kind in MANOEUVRES[spec.axis]:
            for cond, (_, _, _, inside) in CONDITIONS.items():
                a = fly(name, kind, cond, teacher=False)
                t = fly(name, kind, cond, teacher=True)
                flights.append({"controller": name, "manoeuvre": kind, "condition": cond,
                                "inside_training_conditions": inside, "anfis": a,
                                "teacher": t})
                for sig in a["metrics"]:
                    ma, mt = a["metrics"][sig], t["metrics"][sig]
                    beta = (f"{fmt(a['max_abs_beta_deg'], '.1f')}/"
                            f"{fmt(t['max_abs_beta_deg'], '.1f')}")
                    div = " DIVERGED" if a["diverged"] else ""
                    print(f"{name:<23}{kind:<14}{cond:<19}{'yes' if inside else 'no':<4}"
                          f"{sig:<8}{fmt(ma['settling_time_s'], '.2f'):>7}"
                          f"{fmt(ma['overshoot_pct'], '.1f'):>7}{fmt(ma['rms_error'], '.4f'):>8}"
                          f"  |{fmt(mt['settling_time_s'], '.2f'):>7}"
                          f"{fmt(mt['overshoot_pct'], '.1f'):>7}"
                          f"{fmt(mt['rms_error'], '.4f'):>8}  {beta:>17}{div}")
    n_div = sum(f["anfis"]["diverged"] for f in flights)
    print(f"\n{len(flights)} manoeuvres x (ANFIS, teacher); ANFIS diverged in {n_div}. "
          "Ts: 2 % settling (- = not settled in the record or no step), Mp: overshoot, "
          "RMS: tracking error (rad)")
    report = {"provenance": provenance(extra={
                             "made_by": "scripts/anfis_report.py", "epochs": args.epochs,
                             "seed": args.seed, "retrained": args.train,
                             "evaluation_turbulence_seeds": list(EVAL_SEEDS),
                             "conditions": {k: {"airspeed_mps": v[0], "altitude_m": v[1],
                                                "turbulence_seed": v[2],
                                                "inside_training_conditions": v[3]}
                                            for k, v in CONDITIONS.items()},
                             "wall_s": time.perf_counter() - t0}),
              "models": models, "flights": flights}
    path = write_json(out / "report.json", report)
    print(f"wrote {path} ({time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
