"""GA (GAOT-faithful) against scipy's differential evolution on a JSBSim loop, at the GA's
evaluation budget (the issue's target: GA within 5 % of DE's best ITAE, no more evaluations).

Both optimise the same objective (jsbcub.tuning.AxisCost: ITAE of the 0.087 rad step on
JSBSim) through the same process pool; the budget is counted by a recorder, not estimated
(jsbcub.ga.compare_with_de). Writes a JSON summary and the best-ITAE-vs-evaluations plot.

Usage: python scripts/ga_vs_de.py [--loop pitch] [--controller pid] [--pop 40] [--gens 60]
       [--operators thesis|gaot] [--seed 1] [--workers 2] [--out DIR | --install]
(default out: runs/ga_vs_de; --install writes controllers/tuned/ga_vs_de/, the committed
result of the defaults)
"""

from __future__ import annotations

import time

from jsbcub.ga import compare_with_de
from jsbcub.io import output_set, write_json
from jsbcub.provenance import provenance
from jsbcub.scriptargs import artifact_path, script_parser
from jsbcub.tuning import (
    AxisCost,
    default_fuzzy_scaling,
    get_axis,
    make_axis_evaluator,
    tuning_config,
)

ARTIFACT = "controllers/tuned/ga_vs_de"


def main() -> None:
    ap = script_parser(__doc__, artifact=ARTIFACT, default_out="runs/ga_vs_de")
    ap.add_argument("--loop", default="pitch", choices=("pitch", "roll", "yaw"),
                    help="the loop (default pitch)")
    ap.add_argument("--controller", default="pid", choices=("pid", "fuzzy-pid"),
                    help="the controller tuned (default pid)")
    ap.add_argument("--pop", type=int, default=40, choices=range(2, 1001), metavar="N",
                    help="GA population (default 40)")
    ap.add_argument("--gens", type=int, default=60, choices=range(1, 10001), metavar="N",
                    help="GA generations (default 60)")
    ap.add_argument("--operators", default="gaot", choices=("gaot", "thesis"),
                    help="GA mutations: GAOT's default mix or the thesis's (default gaot)")
    ap.add_argument("--seed", type=int, default=1, help="GA and DE seed (default 1)")
    ap.add_argument("--workers", type=int, default=2, choices=range(1, 65), metavar="N",
                    help="processes (default 2); the result does not depend on it")
    a = ap.parse_args()
    cfg = tuning_config(a.loop, a.controller, pop=a.pop, gens=a.gens, seed=a.seed,
                        operators=a.operators)
    k1, k2 = default_fuzzy_scaling(get_axis(a.loop)) if a.controller == "fuzzy-pid" \
        else (None, None)
    cost = AxisCost(a.loop, a.controller, k1=k1, k2=k2)
    t0 = time.perf_counter()
    ev, backend = make_axis_evaluator(cost, a.workers)
    with ev:
        cmp = compare_with_de(ev, cfg)
    wall = time.perf_counter() - t0
    out = artifact_path(a, ARTIFACT)
    stem = f"{a.loop}_{a.controller}_{a.operators}"
    res = {"provenance": provenance(seeds={"ga": a.seed, "de": a.seed}, extra={
               "made_by": "scripts/ga_vs_de.py", "backend": backend, "workers": a.workers,
               "wall_s": wall}),
           "loop": a.loop, "controller": a.controller, "operators": a.operators,
           "seed": a.seed, "pop": a.pop, "gens": a.gens, "budget": cmp.budget,
           "ga_best_itae": cmp.ga_best_cost, "ga_x": cmp.ga.x.tolist(),
           "de_best_itae_at_budget": cmp.de_best_cost, "de_x": cmp.de_x.tolist(),
           "de_evaluations": cmp.de_evaluations, "de_final_itae": cmp.de_final_cost,
           "ratio_ga_over_de": cmp.ratio, "within_5_percent": cmp.ratio <= 1.05}
    with output_set(out) as stage:
        cmp.plot(stage / f"{stem}.png",
                 f"GA ({a.operators} mutations) vs DE, {a.loop} {a.controller}")
        write_json(stage / f"{stem}.json", res)
    print(f"{a.loop} {a.controller}, {cmp.budget} evaluations each ({a.operators} mutations, "
          f"seed {a.seed}): GA best ITAE {cmp.ga_best_cost:.6g}, DE {cmp.de_best_cost:.6g} "
          f"-> GA/DE {cmp.ratio:.4f} ({'within' if cmp.ratio <= 1.05 else 'NOT within'} "
          f"5 %); {wall:.0f} s; wrote {out / stem}.json, .png")


if __name__ == "__main__":
    main()
