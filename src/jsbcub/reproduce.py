"""`jsbcub reproduce`: regenerate every committed artifact from the source tree and diff it.

Each :class:`Target` names the command that makes some committed files (the same command a
user runs, with its output sent to a staging folder) and the committed files it makes. A
check runs the target into ``<out>/<target>/`` and compares what it wrote with what is
committed:

* JSON: structure and values; the volatile part of the ``provenance`` object (date, git
  commit, versions, command line, wall times) is ignored, everything else must agree. Floats
  agree when ``|a - b| <= rtol * max(|a|, |b|)``; the default ``rtol = 0`` asks for the same
  bits (the runs are deterministic on one machine and pinned versions).
* NPZ: the same arrays, bit for bit unless ``rtol`` is given.
* Text (Markdown, XML, CSV) and PNG: the same bytes.

``--install`` replaces the committed files by the regenerated ones, target by target in
dependency order, so that a target that reads an upstream artifact (the GA reads the
classical gains, the comparison reads the tuned controllers) sees the regenerated one.
Nothing is written outside ``--out`` unless ``--install`` is given. Reproduction needs the
source tree (the scripts and the committed files), not an installed wheel.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Target", "TARGETS", "Difference", "TargetResult", "compare_files", "get_target",
           "run_target", "install_target", "dependency_order", "recorded_runtimes",
           "record_runtimes", "VOLATILE_PROVENANCE_KEYS", "repo_root"]

# Keys of a `provenance` object that say when, where and by whom a file was made: they
# change on every run and are not compared. Everything else in provenance (seeds, budgets,
# the GA configuration, training results) is part of the artifact.
VOLATILE_PROVENANCE_KEYS = frozenset({
    "date", "git", "versions", "platform", "command", "jsbcub",    # jsbcub.provenance
    "wall_s", "wall_s_this_session", "run_dir", "workers", "backend",   # how a run ran
})


def repo_root() -> Path:
    """The source checkout this package runs from (the folder with pyproject.toml and
    scripts/); a clear error if jsbcub is installed from a wheel."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "pyproject.toml").is_file() and (parent / "scripts").is_dir() \
                and (parent / "src" / "jsbcub").is_dir():
            return parent
    from .errors import InputError
    raise InputError("jsbcub reproduce: needs the source tree (pyproject.toml, scripts/, "
                     "the committed artifacts); clone the repository and install it with "
                     "`pip install -e .`")


@dataclass(frozen=True)
class Target:
    """One regeneration step: `argv` (``{py}`` the interpreter, ``{out}`` the staging
    folder) writes `outputs`, a map from the staged path (relative to ``{out}``) to the
    committed path (relative to the repository root)."""

    name: str
    argv: tuple[str, ...]
    outputs: dict[str, str]
    what: str
    ci: bool = True
    depends: tuple[str, ...] = ()
    # a Python-level check instead of a command (same contract: write into `out`)
    func: Callable[[Path], None] | None = field(default=None, compare=False)


def _tuned_costs(out: Path) -> None:
    """Re-fly every committed tuned controller on JSBSim: the GA's objective at its genes
    (`best_cost`) and the verification the record reports (`verified_nonlinear`)."""
    from .axes import (
        AXES,
        CONTROLLER_KINDS,
        evaluate_controller,
        genes_from_gains,
        load_tuned,
    )
    from .io import write_json
    from .tuning import AxisCost
    for axis in AXES:
        for kind in CONTROLLER_KINDS:
            got = load_tuned(axis, kind)
            if got is None:
                continue
            spec, rec = got
            cost = AxisCost(axis, kind, rec["provenance"].get("objective", "itae"),
                            k1=spec.k1, k2=spec.k2)
            write_json(out / f"{axis}_{kind.replace('-', '_')}.json",
                       {"loop": axis, "kind": kind,
                        "best_cost": cost(genes_from_gains(spec)),
                        "verified_nonlinear": evaluate_controller(axis, spec)})


def _model(out: Path) -> None:
    """Trim, modes and effectiveness at the design point (15 m/s, 150 m), as `jsbcub trim
    --json` and `jsbcub modes --json` print them."""
    from .io import write_json
    from .linearize import linearize
    from .modes import analyse_modes
    from .provenance import provenance
    from .sim import Simulator
    from .trim import trim
    sim = Simulator()
    tr = trim(sim, airspeed=15.0, altitude=150.0)
    ma = analyse_modes(linearize(sim, tr))
    write_json(out / "model.json", {"provenance": provenance(), "trim": tr.summary(),
                                    **ma.to_dict()})


def _gym_returns(out: Path) -> None:
    """jsbcub.envs.example_returns (examples/gym_cub.py), seed 1, calm and Dryden."""
    from .envs import example_returns
    from .io import write_json
    from .provenance import provenance
    write_json(out / "gym_returns.json", {
        "provenance": provenance(seeds={"episode": 1}), "task": "pitch", "reference_rad": 0.087,
        "calm": example_returns(1, None), "dryden": example_returns(1, "dryden")})


#: The settings of docs/results/modes_flown.json: (JSBSim step s or None for the default,
#: integrators or None for jsbcub's defaults, JSBSim's own if "jsbsim").
MODES_FLOWN_SETTINGS = {"default": (None, None), "jsbsim_integrators": (None, "jsbsim"),
                        "default_960hz": (1.0 / 960.0, None)}


def _modes_flown(out: Path) -> None:
    """Every mode excited alone and flown free on JSBSim, its eigenvalue fitted
    (jsbcub.validation.flown_modes, the rows of `jsbcub validate modes-flown`) at 15 m/s,
    150 m, for each of MODES_FLOWN_SETTINGS; no timings (they do not reproduce). The
    engine-state model's eigenvalues (linearize(..., engine="state"), issue 12 item 2) are
    in the rows' *_engine_state keys."""
    from .io import write_json
    from .linearize import linearize
    from .modes import analyse_modes
    from .provenance import provenance
    from .sim import DEFAULT_DT, JSBSIM_INTEGRATORS, Simulator
    from .trim import trim
    from .validation import flown_modes
    settings = {}
    for key, (dt, integ) in MODES_FLOWN_SETTINGS.items():
        sim = Simulator(dt=DEFAULT_DT if dt is None else dt,
                        integrators=JSBSIM_INTEGRATORS if integ == "jsbsim" else None)
        tr = trim(sim, airspeed=15.0, altitude=150.0)
        lin = linearize(sim, tr)
        ma_engine = analyse_modes(linearize(sim, tr, engine="state"))
        settings[key] = {"dt_s": sim.dt, "integrators": sim.integrators,
                         "modes": [m.to_dict() for m in flown_modes(
                             sim, tr, lin, analyse_modes(lin), ma_engine=ma_engine)]}
    write_json(out / "modes_flown.json", {"provenance": provenance(), "airspeed_mps": 15.0,
                                          "altitude_m": 150.0, "settings": settings})


def _scenarios(out: Path) -> None:
    """Fly every bundled scenario in calm air; their metrics, one file."""
    from .io import write_json
    from .provenance import provenance
    from .resources import bundled_scenarios, resolve_scenario
    from .scenario import load_scenario, run_scenario
    res = {}
    for name in bundled_scenarios():
        r = run_scenario(load_scenario(resolve_scenario(name)))
        r.pop("provenance", None)
        res[name] = r
    write_json(out / "scenarios.json", {"provenance": provenance(), "scenarios": res})


def _docs(out: Path) -> None:
    from .docblocks import render_documents
    render_documents(out, repo_root())


def _tuned_costs_outputs() -> dict[str, str]:
    # compared against a view of the committed records (see _committed_view)
    return {f"{a}_{k}.json": f"controllers/tuned/{a}_{k}.json"
            for a in ("pitch", "roll", "yaw") for k in ("pid", "fuzzy_pid")}


def _tune(axis: str, kind: str) -> Target:
    k = kind.replace("-", "_")
    return Target(
        f"tune_{axis}_{k}",
        ("{py}", "-m", "jsbcub", "tune", axis, "--controller", kind, "--seed", "1",
         "--pop", "80", "--gens", "220", "--workers", "2", "--quiet", "--out",
         "{out}"),
        {f"{axis}_{k}.json": f"controllers/tuned/{axis}_{k}.json"},
        f"GA-tune the {axis} {kind} (80 x 220, seed 1, 2 workers)", ci=False,
        depends=("classical", "axis_classic"))


def _anfis(name: str) -> Target:
    return Target(
        f"anfis_{name}",
        ("{py}", "-m", "jsbcub", "anfis", "train", name, "--epochs", "30", "--seed", "1",
         "--record", "--no-plots", "--out", "{out}"),
        {f"{name}.json": f"controllers/anfis/{name}.json",
         f"data/{name}.npz": f"controllers/anfis/data/{name}.npz",
         f"data/{name}.json": f"controllers/anfis/data/{name}.json"},
        f"record the {name} ANFIS dataset from the classical teacher and train it",
        depends=("classical",))


_TUNE_NAMES = tuple(f"tune_{a}_{k}" for a in ("pitch", "roll", "yaw")
                    for k in ("pid", "fuzzy_pid"))


def _tune_robust(axis: str, kind: str) -> Target:
    """GA-tune `axis`'s `kind` on the robust objective (jsbcub tune --robust 3: the mean
    cost over calm air and 3 moderate Dryden seeds; 40 x 60, seed 1)."""
    k = kind.replace("-", "_")
    return Target(
        f"tune_{axis}_{k}_robust",
        ("{py}", "-m", "jsbcub", "tune", axis, "--controller", kind, "--robust",
         "3", "--seed", "1", "--pop", "40", "--gens", "60", "--workers", "2", "--quiet",
         "--out", "{out}"),
        {f"{axis}_{k}.json": f"controllers/tuned/robust/{axis}_{k}.json"},
        f"GA-tune the {axis} {kind} on the robust objective (calm air and 3 moderate "
        "Dryden seeds; 40 x 60, seed 1)", ci=False,
        depends=("classical",) if axis == "pitch" else ("classical", "axis_classic"))


_ROBUST_TUNE_NAMES = tuple(f"tune_{a}_{k}_robust" for a in ("pitch", "roll", "yaw")
                           for k in ("fuzzy_pid", "pid"))
# The robustness target's extras: each loop's robust fuzzy PID and robust PID, labelled
# apart from the comparison's calm-air fuzzy_pid_ga and ga_pid (robustness_stats.py pairs
# them with classic_pid by these labels).
ROBUST_LABELS = {"fuzzy_pid": "fuzzy_pid_ga_robust", "pid": "ga_pid_robust"}
_ROBUST_EXTRAS = tuple(x for a in ("pitch", "roll", "yaw") for k in ("fuzzy_pid", "pid")
                       for x in ("--extra", f"{a}={ROBUST_LABELS[k]}:"
                                 f"controllers/tuned/robust/{a}_{k}.json"))

TARGETS: tuple[Target, ...] = (
    Target("aircraft", ("{py}", "-m", "jsbcub", "build-aircraft", "--out", "{out}"),
           {"j3cub.xml": "aircraft/j3cub/j3cub.xml", "README.md": "aircraft/j3cub/README.md",
            "Systems/jsbcub_autopilot.xml": "aircraft/j3cub/Systems/jsbcub_autopilot.xml"},
           "render the JSBSim aircraft and its coefficient table from coefficients.toml"),
    Target("classical", ("{py}", "scripts/design_classical.py", "--out",
                         "{out}/classical.json", "--plots", "{out}/plots"),
           {"classical.json": "controllers/classical.json"},
           "design the chapter-5 classical loops on the linear model", depends=("aircraft",)),
    Target("classical_geometry", ("{py}", "scripts/design_classical.py", "--aircraft",
                                  "j3cub_geometry", "--out",
                                  "{out}/classical_j3cub_geometry.json", "--plots",
                                  "{out}/plots"),
           {"classical_j3cub_geometry.json": "controllers/classical_j3cub_geometry.json"},
           "the same chapter-5 design rules on the geometry twin's linear model: the "
           "autopilot adapted to it (gains = \"classical_j3cub_geometry\")", ci=False,
           depends=("geometry_twin",)),
    Target("twin_autopilot", ("{py}", "scripts/twin_autopilot.py", "--out", "{out}"),
           {"twin_autopilot.json": "docs/results/twin_autopilot.json"},
           "the chapter-5 scenarios' nominal flights on the geometry twin with j3cub's "
           "autopilot and with the one adapted to the twin, against their requirements",
           depends=("classical", "classical_geometry", "geometry_twin")),
    Target("axis_classic", ("{py}", "scripts/design_axis_pid.py", "--out",
                            "{out}/axis_classic.json"),
           {"axis_classic.json": "controllers/axis_classic.json"},
           "design our classic roll and yaw PIDs of the comparison", depends=("aircraft",)),
    Target("pitch_schedule", ("{py}", "scripts/design_schedule.py", "--out",
                              "{out}/pitch_schedule.json"),
           {"pitch_schedule.json": "controllers/pitch_schedule.json"},
           "design the pitch PID / airspeed PI gain schedule over the envelope",
           depends=("classical",)),
    Target("tuned_costs", (), _tuned_costs_outputs(),
           "re-fly the committed GA-tuned controllers: their reported costs",
           depends=("classical", "axis_classic", *_TUNE_NAMES), func=_tuned_costs),
    *(_tune(a, k) for a in ("pitch", "roll", "yaw") for k in ("pid", "fuzzy-pid")),
    *(_anfis(n) for n in ("pitch", "lateral_bank_sideslip", "lateral_yaw_rudder",
                          "lateral_roll_sideslip")),
    Target("comparison", ("{py}", "scripts/compare_all.py", "--out", "{out}"),
           {"comparison.json": "controllers/tuned/comparison.json",
            "comparison.md": "controllers/tuned/comparison.md"},
           "the chapter-6 comparison tables, calm and turbulent, with the ANFIS rows",
           depends=("tuned_costs", "anfis_pitch", "anfis_lateral_bank_sideslip",
                    "anfis_lateral_roll_sideslip", *_TUNE_NAMES)),
    Target("ga_vs_de", ("{py}", "scripts/ga_vs_de.py", "--out", "{out}"),
           {"pitch_pid_gaot.json": "controllers/tuned/ga_vs_de/pitch_pid_gaot.json",
            "pitch_pid_gaot.png": "controllers/tuned/ga_vs_de/pitch_pid_gaot.png"},
           "GA against differential evolution at the GA's budget on the pitch loop",
           ci=False, depends=("classical", "axis_classic")),
    Target("anfis_report", ("{py}", "scripts/anfis_report.py", "--out", "{out}"),
           {"report.json": "controllers/anfis/report.json"},
           "fly the ANFIS controllers and their teachers inside and outside the training "
           "conditions", depends=tuple(f"anfis_{n}" for n in (
               "pitch", "lateral_bank_sideslip", "lateral_yaw_rudder",
               "lateral_roll_sideslip"))),
    Target("model", (), {"model.json": "docs/results/model.json"},
           "trim, the five modes and the effectiveness ratios at 15 m/s, 150 m",
           depends=("aircraft",), func=_model),
    Target("geometry_twin", ("{py}", "scripts/build_geometry_twin.py", "--from-json", "--out",
                             "{out}"),
           {f: f"aircraft/j3cub_geometry/{f}" for f in (
               "coefficients.toml", "j3cub_geometry.xml", "README.md", "vlm_results.json",
               "Systems/j3cub_fcs.xml", "Systems/jsbcub_autopilot.xml", "Engines/gas26cc.xml",
               "Engines/prop16x10.xml")},
           "the geometry twin from geometry.toml and the committed AVL results (without "
           "--from-json the script re-runs AVL: pip install .[geometry])"),
    Target("aircraft_twins", ("{py}", "-m", "jsbcub", "aircraft-compare", "--out", "{out}"),
           {"aircraft_twins.json": "docs/results/aircraft_twins.json"},
           "the thesis, the calibrated model and the geometry twin side by side: "
           "derivatives and the five modes (jsbcub.twins)",
           depends=("aircraft", "geometry_twin")),
    Target("scenarios", (), {"scenarios.json": "docs/results/scenarios.json"},
           "fly every bundled scenario (scripts/scenarios/*.toml) in calm air: metrics",
           depends=("classical", "pitch_schedule", "anfis_pitch",
                    "anfis_lateral_bank_sideslip"), func=_scenarios),
    Target("fidelity", (), {"modes_flown.json": "docs/results/modes_flown.json"},
           "every mode flown free on JSBSim against the linear model: default step and "
           "integrators, JSBSim's integrators, 1/960 s", depends=("aircraft",),
           func=_modes_flown),
    Target("turbulence_spectra", ("{py}", "scripts/fig_turbulence_spectra.py", "--out",
                                  "{out}"),
           {"turbulence_spectra.png": "docs/figures/turbulence_spectra.png",
            "turbulence_spectra.json": "docs/results/turbulence_spectra.json"},
           "Welch spectra of the von Karman and Dryden turbulence against MIL-F-8785C: the "
           "figure and the band gaps and sigma errors"),
    Target("flying_qualities", ("{py}", "-m", "jsbcub", "flying-qualities", "--out", "{out}"),
           {"flying_qualities.json": "docs/results/flying_qualities.json"},
           "MIL-F-8785C Class I levels (Category B) of the airframe and of every classical "
           "design closed on the linear model", depends=("aircraft", "classical")),
    Target("flying_qualities_geometry", ("{py}", "-m", "jsbcub", "flying-qualities",
                                         "--aircraft", "j3cub_geometry", "--out", "{out}"),
           {"flying_qualities.json": "docs/results/flying_qualities_j3cub_geometry.json"},
           "the same levels on the geometry twin, open loop and with each design of the "
           "autopilot adapted to it", depends=("geometry_twin", "classical_geometry")),
    Target("gym_returns", (), {"gym_returns.json": "docs/results/gym_returns.json"},
           "examples/gym_cub.py's episodes on jsbcub/Cub-v0: a random policy's and the "
           "classic PID's return, calm and in turbulence", depends=("classical",),
           func=_gym_returns),
    *(_tune_robust(a, k) for a in ("pitch", "roll", "yaw") for k in ("fuzzy-pid", "pid")),
    Target("robustness", ("{py}", "scripts/robustness_stats.py", "--out", "{out}",
                          "--samples", "200", "--seed", "1", "--workers", "2",
                          *_ROBUST_EXTRAS),
           {"robustness.json": "docs/results/robustness.json"},
           "the chapter-6 comparison loops in Monte Carlo (200 samples, turbulence x "
           "parameters) on both aircraft, with the robustly tuned fuzzy PID and PID of each "
           "loop: p_meet per requirement, divergence, the paired fuzzy PID + GA (calm-air "
           "and robust objective) and robust GA PID vs classic PID ITAE verdicts (about "
           "40 min on 2 cores)", ci=False,
           depends=("classical", "axis_classic", "geometry_twin", *_TUNE_NAMES,
                    *_ROBUST_TUNE_NAMES)),
    Target("robustness_scenarios", ("{py}", "scripts/scenario_robustness.py", "--out",
                                    "{out}", "--samples", "200", "--seed", "1", "--workers",
                                    "2"),
           {"robustness_scenarios.json": "docs/results/robustness_scenarios.json"},
           "the chapter-5 scenarios in Monte Carlo (200 samples; j3cub turbulence x "
           "parameters, the geometry twin turbulence) on both aircraft: p_meet per "
           "requirement, divergence, beside the nominal calm-air flight (about 35 min on 2 "
           "cores)", ci=False, depends=("classical", "geometry_twin")),
    Target("docs", (), {"README.md": "README.md",
                        "controllers/README.md": "controllers/README.md",
                        "controllers/anfis/README.md": "controllers/anfis/README.md"},
           "the numbers quoted in the READMEs (generated blocks, jsbcub.docblocks)",
           depends=("comparison", "ga_vs_de", "anfis_report", "scenarios", "model",
                    "fidelity", "turbulence_spectra", "flying_qualities",
                    "flying_qualities_geometry", "aircraft_twins", "twin_autopilot",
                    "gym_returns", "robustness", "robustness_scenarios",
                    *_TUNE_NAMES, *_ROBUST_TUNE_NAMES),
           func=_docs),
)


def get_target(name: str) -> Target:
    for t in TARGETS:
        if t.name == name:
            return t
    from .errors import InputError
    raise InputError(f"reproduce: unknown target {name!r}; valid: "
                     f"{', '.join(t.name for t in TARGETS)}")


# -- comparison -----------------------------------------------------------------------------

@dataclass
class Difference:
    """One way a regenerated file differs from the committed one."""

    path: str
    where: str
    committed: str
    regenerated: str

    def __str__(self) -> str:
        return (f"{self.path}: {self.where}: committed {self.committed}, regenerated "
                f"{self.regenerated}")


def _short(v: Any) -> str:
    s = json.dumps(v) if not isinstance(v, str) else repr(v)
    return s if len(s) <= 60 else s[:57] + "..."


def _close(a: float, b: float, rtol: float) -> bool:
    if a == b:
        return True
    if math.isnan(a) and math.isnan(b):
        return True
    return rtol > 0 and abs(a - b) <= rtol * max(abs(a), abs(b))


def _walk(path: str, where: str, a: Any, b: Any, rtol: float, out: list[Difference],
          in_provenance: bool = False) -> None:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if in_provenance and k in VOLATILE_PROVENANCE_KEYS:
                continue
            if k not in a or k not in b:
                out.append(Difference(path, f"{where}/{k}", "absent" if k not in a else "present",
                                      "absent" if k not in b else "present"))
                continue
            _walk(path, f"{where}/{k}", a[k], b[k], rtol, out,
                  in_provenance or k == "provenance")
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(Difference(path, f"{where} (length)", str(len(a)), str(len(b))))
            return
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _walk(path, f"{where}[{i}]", x, y, rtol, out, in_provenance)
        return
    num = (int, float)
    if isinstance(a, num) and isinstance(b, num) and not isinstance(a, bool) \
            and not isinstance(b, bool):
        if not _close(float(a), float(b), rtol):
            out.append(Difference(path, where or "/", _short(a), _short(b)))
        return
    if a != b:
        out.append(Difference(path, where or "/", _short(a), _short(b)))


def compare_files(committed: Path, regenerated: Path, label: str, rtol: float = 0.0
                  ) -> list[Difference]:
    """The differences between a committed artifact and its regenerated twin."""
    if not regenerated.is_file():
        return [Difference(label, "file", "present", "not written")]
    if not committed.is_file():
        return [Difference(label, "file", "absent", "present")]
    suffix = committed.suffix.lower()
    diffs: list[Difference] = []
    if suffix == ".json":
        _walk(label, "", json.loads(committed.read_text()), json.loads(regenerated.read_text()),
              rtol, diffs)
    elif suffix == ".npz":
        import numpy as np
        with np.load(committed, allow_pickle=False) as za, \
                np.load(regenerated, allow_pickle=False) as zb:
            for k in sorted(set(za.files) | set(zb.files)):
                if k not in za.files or k not in zb.files:
                    diffs.append(Difference(label, k, "present" if k in za.files else
                                            "absent", "present" if k in zb.files else "absent"))
                    continue
                x, y = za[k], zb[k]
                if x.shape != y.shape or x.dtype != y.dtype:
                    diffs.append(Difference(label, f"{k} (shape)", f"{x.dtype}{x.shape}",
                                            f"{y.dtype}{y.shape}"))
                elif x.dtype.kind == "f":
                    same = np.array_equal(x, y, equal_nan=True) if rtol == 0 else \
                        np.allclose(x, y, rtol=rtol, atol=0.0, equal_nan=True)
                    if not same:
                        d = float(np.nanmax(np.abs(x - y)))
                        diffs.append(Difference(label, k, "array", f"max |diff| {d:.3g}"))
                elif not np.array_equal(x, y):
                    diffs.append(Difference(label, k, "array", "other values"))
    else:
        ba, bb = committed.read_bytes(), regenerated.read_bytes()
        if ba != bb:
            if suffix == ".png":
                diffs.append(Difference(label, "bytes", f"{len(ba)} B", f"{len(bb)} B"))
            else:
                la, lb = ba.decode(errors="replace").splitlines(), \
                    bb.decode(errors="replace").splitlines()
                for i in range(max(len(la), len(lb))):
                    x = la[i] if i < len(la) else "<end>"
                    y = lb[i] if i < len(lb) else "<end>"
                    if x != y:
                        diffs.append(Difference(label, f"line {i + 1}", _short(x), _short(y)))
                        break
    return diffs


def _committed_view(target: Target, committed: Path, staged: Path) -> Path:
    """tuned_costs compares its re-flown verification with the fields of the committed
    record it corresponds to; write that view next to the staged file."""
    if target.name != "tuned_costs":
        return committed
    rec = json.loads(committed.read_text())
    kind = rec["controller"]["kind"]
    view = {"loop": rec["loop"], "kind": kind, "best_cost": rec["best_cost"],
            "verified_nonlinear": rec.get("verified_nonlinear")}
    p = staged.with_name(staged.stem + ".committed.json")
    p.write_text(json.dumps(view, indent=2) + "\n")
    return p


# -- running --------------------------------------------------------------------------------

@dataclass
class TargetResult:
    target: str
    ok: bool
    wall_s: float
    differences: list[Difference]
    error: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return {"target": self.target, "ok": self.ok, "wall_s": self.wall_s,
                "error": self.error, "differences": [vars(d) for d in self.differences]}


def run_target(target: Target, stage: Path, root: Path, rtol: float = 0.0,
               log: Any = None) -> TargetResult:
    """Run one target into `stage` (emptied first) and compare its outputs."""
    if stage.exists():
        shutil.rmtree(stage)
    stage.mkdir(parents=True)
    t0 = time.perf_counter()
    if target.func is not None:
        try:
            target.func(stage)
        except Exception as e:       # noqa: BLE001 - reported per target, the run goes on
            return TargetResult(target.name, False, time.perf_counter() - t0, [],
                                f"{type(e).__name__}: {e}")
    else:
        argv = [a.replace("{py}", sys.executable).replace("{out}", str(stage))
                for a in target.argv]
        env = dict(os.environ, PYTHONHASHSEED="0", MPLBACKEND="Agg")
        with open(stage / "log.txt", "w") as fh:
            r = subprocess.run(argv, cwd=root, stdout=fh, stderr=subprocess.STDOUT, env=env,
                               stdin=subprocess.DEVNULL, check=False)
        if r.returncode != 0:
            tail = (stage / "log.txt").read_text().strip().splitlines()[-1:] or [""]
            return TargetResult(target.name, False, time.perf_counter() - t0, [],
                                f"exit {r.returncode}: {tail[0]}")
    wall = time.perf_counter() - t0
    diffs: list[Difference] = []
    for staged, committed in target.outputs.items():
        c = _committed_view(target, root / committed, stage / staged) \
            if (root / committed).is_file() else root / committed
        diffs += compare_files(c, stage / staged, committed, rtol)
    return TargetResult(target.name, not diffs, wall, diffs)


def install_target(target: Target, stage: Path, root: Path) -> list[str]:
    """Copy a target's regenerated files over the committed ones (atomically each)."""
    from .io import atomic_write
    done = []
    for staged, committed in target.outputs.items():
        if target.name == "tuned_costs":
            continue                     # a check only: the records come from the GA runs
        data = (stage / staged).read_bytes()
        atomic_write(root / committed, lambda fh, d=data: fh.write(d), binary=True)
        done.append(committed)
    return done


def dependency_order(targets: Sequence[Target]) -> list[Target]:
    """`targets` with each one's dependencies among them before it."""
    names = {t.name for t in targets}
    done: list[Target] = []
    seen: set[str] = set()

    def visit(t: Target) -> None:
        if t.name in seen:
            return
        seen.add(t.name)
        for d in t.depends:
            if d in names:
                visit(get_target(d))
        done.append(t)
    for t in targets:
        visit(t)
    return done


def recorded_runtimes(root: Path) -> dict[str, float]:
    """Wall time of each target when it was last installed (docs/reproduce-runtimes.json;
    empty if the file is missing or unreadable)."""
    p = root / "docs" / "reproduce-runtimes.json"
    try:
        return {k: float(v) for k, v in json.loads(p.read_text())["wall_s"].items()}
    except (OSError, ValueError, KeyError, TypeError):
        return {}


def record_runtimes(root: Path, results: Sequence[TargetResult]) -> None:
    """Write the wall times of the installed targets into docs/reproduce-runtimes.json."""
    times = recorded_runtimes(root)
    times.update({r.target: round(r.wall_s, 1) for r in results if r.error is None})
    from .io import write_json
    write_json(root / "docs" / "reproduce-runtimes.json",
               {"about": "wall time of each `jsbcub reproduce` target when it was last "
                         "installed (2 cores)", "wall_s": dict(sorted(times.items()))})
