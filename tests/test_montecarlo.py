"""Monte Carlo (jsbcub.montecarlo, jsbcub.uncertainty): draws within their ranges and fixed
by (seed, index), parameters that take effect and do not leak between samples, the same
samples on every backend and across a checkpoint/resume, worst samples that replay as
scenario files, and the statistics (Wilson intervals, paired bootstrap) doing their job."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from jsbcub.errors import InputError
from jsbcub.montecarlo import (
    CHECKPOINT_NAME,
    SampleRunner,
    _resolve_target,
    paired_comparison,
    run_montecarlo,
    sample_draws,
    wilson_interval,
)
from jsbcub.uncertainty import (
    CG_SHIFT_M,
    MASS_FRACTION,
    NOMINAL_SERVO_BANDWIDTH,
    SERVO_FRACTION,
    apply_parameters,
    coefficient_ranges,
)

SHORT = """name = "mc_short"
duration_s = 1.0
seed = 1
[trim]
airspeed_mps = 15.0
altitude_m = 150.0
[controller]
gains = "classical"
loops = ["pitch_attitude_pid", "airspeed_hold", "roll_attitude", "yaw_damper"]
[[command]]
signal = "theta"
type = "step"
at_s = 0.0
value = 0.087
[outputs]
track = ["theta"]
[[requirement]]
name = "overshoot"
metric = "theta.overshoot_pct"
max = 10.0
[[requirement]]
name = "rms"
metric = "theta.rms_error"
max = 0.03
"""


@pytest.fixture(scope="module")
def short(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("mc") / "mc_short.toml"
    p.write_text(SHORT)
    return p


def test_draws_within_documented_ranges_and_fixed_by_seed_and_index() -> None:
    ranges = coefficient_ranges()
    assert {"Cmalpha", "Cmq", "Cnr", "Clp"} <= set(ranges)
    assert "CLalpha" not in ranges          # baked into the lift table: not run-time
    seen = []
    for i in range(300):
        p = sample_draws(5, i)["parameters"]
        assert abs(p["mass_scale"] - 1.0) <= MASS_FRACTION
        assert abs(p["cg_shift_m"]) <= CG_SHIFT_M
        assert abs(p["servo_bandwidth_rad_s"] / NOMINAL_SERVO_BANDWIDTH - 1) <= SERVO_FRACTION
        for name, v in p["coefficients"].items():
            lo, _, hi = ranges[name]
            assert lo <= v <= hi, name
        seen.append(p["coefficients"]["Cmalpha"])
    lo, _, hi = ranges["Cmalpha"]
    # uniform over the range: the draws spread over it (each tenth of it visited)
    hist, _ = np.histogram(seen, bins=10, range=(lo, hi))
    assert hist.min() > 0
    a, b = sample_draws(5, 7), sample_draws(5, 7)
    assert a == b
    assert sample_draws(5, 8)["turbulence_seed"] != a["turbulence_seed"]
    assert sample_draws(6, 7)["turbulence_seed"] != a["turbulence_seed"]
    # the mode keeps parts of the same draw
    t = sample_draws(5, 7, "turbulence")
    assert t["turbulence_seed"] == a["turbulence_seed"] and t["parameters"] == {}
    assert sample_draws(5, 7, "params")["parameters"] == a["parameters"]
    n = sample_draws(5, 7, "none")
    assert n["turbulence_seed"] is None and n["parameters"] == {}


def test_geometry_twin_draws_from_its_own_ranges(short: Path, tmp_path: Path) -> None:
    ranges = coefficient_ranges("j3cub_geometry")
    assert ranges and ranges != coefficient_ranges("j3cub")
    p = sample_draws(5, 0, aircraft="j3cub_geometry")["parameters"]["coefficients"]
    assert set(p) == set(ranges)
    assert all(ranges[k][0] <= v <= ranges[k][2] for k, v in p.items())
    mc = run_montecarlo(str(short), 1, 5, backend="serial", aircraft="j3cub_geometry",
                        out=tmp_path, worst=1)
    assert mc.run["aircraft"] == "j3cub_geometry"
    assert 'aircraft = "j3cub_geometry"' in next((tmp_path / "worst").glob("*.toml")
                                                  ).read_text()


def test_parameters_take_effect_and_are_checked() -> None:
    from jsbcub.sim import Simulator
    from jsbcub.trim import trim
    nominal = Simulator()
    w0, x0 = nominal.fdm["inertia/weight-lbs"], nominal.fdm["metrics/aero-rp-x-in"]
    de0 = trim(nominal, airspeed=15.0, altitude=150.0).inputs[1]
    s = Simulator()
    apply_parameters(s, {"mass_scale": 1.05, "cg_shift_m": 0.02, "servo_bandwidth_rad_s": 8.0,
                         "coefficients": {"Cm0": 0.05}})
    de = trim(s, airspeed=15.0, altitude=150.0).inputs[1]     # and they survive the trim
    assert s.fdm["inertia/weight-lbs"] / w0 == pytest.approx(1.05, rel=1e-9)
    assert (x0 - s.fdm["metrics/aero-rp-x-in"]) * 0.0254 == pytest.approx(0.02, abs=1e-9)
    assert s["fcs/servo-bandwidth-rad_sec"] == pytest.approx(8.0, abs=1e-12)
    assert s["aero/param/Cm0"] == pytest.approx(0.05, abs=1e-12)
    # a nose-up Cm0 (0.05 against 0.027) and the CG aft need more down (+) elevator
    assert de - de0 > 0.005
    with pytest.raises(RuntimeError, match="already"):
        apply_parameters(s, {"mass_scale": 1.0})
    with pytest.raises(InputError, match="Cmalpha.*valid: \\[-3.5"):
        apply_parameters(Simulator(), {"coefficients": {"Cmalpha": 1.0}})
    with pytest.raises(InputError, match="CLalpha: not a run-time"):
        apply_parameters(Simulator(), {"coefficients": {"CLalpha": 5.0}})
    with pytest.raises(InputError, match="mass"):
        apply_parameters(Simulator(), {"mass": 1.0})


def test_servo_bandwidth_changes_the_actuator() -> None:
    """A slower servo lags more: the elevator's first-step response to a command step
    follows w dt / (2 + w dt) of the bilinear lag, so it scales with the bandwidth."""
    from jsbcub.sim import Simulator
    pos = []
    for w in (8.0, 12.0):
        s = Simulator()
        apply_parameters(s, {"servo_bandwidth_rad_s": w})
        s.fdm["fcs/elevator-cmd-rad"] = 0.0
        s.fdm.run()
        s.fdm["fcs/elevator-cmd-rad"] = 0.1
        for _ in range(5):
            s.fdm.run()
        pos.append(s.fdm["fcs/elevator-pos-rad"])
    assert 0.0 < pos[0] < pos[1] < 0.1


def test_no_leakage_between_samples_on_one_worker(short: Path) -> None:
    tgt, _ = _resolve_target(str(short), ())
    run = SampleRunner(tgt, 3, "all", "j3cub")
    a1, b, a2 = run(0), run(1), run(0)
    assert json.dumps(a1) == json.dumps(a2)
    assert a1["metrics"] != b["metrics"]


def _same_bytes(short: Path, tmp_path: Path, backends: dict[str, dict]) -> None:
    outs = {}
    for name, kw in backends.items():
        run_montecarlo(str(short), 5, 11, out=tmp_path / name, batch=3, **kw)
        outs[name] = (tmp_path / name / "samples.json").read_bytes()
    first = next(iter(outs))
    assert len(set(outs.values())) == 1, [k for k in outs if outs[k] != outs[first]]
    assert len(json.loads(outs[first])["samples"]) == 5


def test_same_samples_in_process_and_on_two_pool_workers(short: Path, tmp_path: Path) -> None:
    _same_bytes(short, tmp_path, {"serial": {"backend": "serial"},
                                  "pool2": {"backend": "process", "workers": 2}})


@pytest.mark.slow
def test_same_samples_on_every_backend(short: Path, tmp_path: Path) -> None:
    """In-process, pool of 1 and 2 workers, Dask LocalCluster of 2 workers and a Dask
    scheduler with one worker started here: samples.json byte for byte."""
    distributed = pytest.importorskip("distributed")
    import logging
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address="127.0.0.1:0",
                                  silence_logs=logging.ERROR) as cluster:
        _same_bytes(short, tmp_path, {
            "serial": {"backend": "serial"},
            "pool1": {"backend": "process", "workers": 1},
            "pool2": {"backend": "process", "workers": 2},
            "dask2": {"backend": "dask", "workers": 2},
            "scheduler": {"backend": "dask", "scheduler": cluster.scheduler_address}})


def test_resume_gives_the_same_bytes(short: Path, tmp_path: Path) -> None:
    full = run_montecarlo(str(short), 5, 2, backend="serial", out=tmp_path / "a", batch=2)
    part = run_montecarlo(str(short), 5, 2, backend="serial", out=tmp_path / "b", batch=2,
                          stop_after=3)
    assert not part.complete and len(part.samples) == 3
    assert not (tmp_path / "b" / "samples.json").exists()
    assert (tmp_path / "b" / CHECKPOINT_NAME).is_file()
    with pytest.raises(InputError, match="another run"):
        run_montecarlo(str(short), 5, 3, backend="serial", out=tmp_path / "b", resume=True)
    with pytest.raises(InputError, match="checkpoint is there"):
        run_montecarlo(str(short), 5, 2, backend="serial", out=tmp_path / "b")
    res = run_montecarlo(str(short), 5, 2, backend="serial", out=tmp_path / "b", resume=True)
    assert res.complete
    for f in ("samples.json", CHECKPOINT_NAME):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
    sa = json.loads((tmp_path / "a" / "summary.json").read_text())
    sb = json.loads((tmp_path / "b" / "summary.json").read_text())
    sa.pop("provenance"), sb.pop("provenance")
    assert sa == sb and full.summary == res.summary


def test_worst_sample_replays_as_a_scenario(short: Path, tmp_path: Path) -> None:
    from jsbcub.scenario import load_scenario, run_scenario
    mc = run_montecarlo(str(short), 4, 4, backend="serial", out=tmp_path, worst=3)
    files = sorted((tmp_path / "worst").glob("*.toml"))
    assert len(files) == 3 and (tmp_path / "metrics.png").stat().st_size > 1000
    flown = 0
    for f in files:
        i = int(f.stem.rsplit("_", 1)[1])
        sample = mc.samples[i]
        sc = load_scenario(f)
        assert sc.parameters == sample["parameters"]
        if sample["failed"] == "trim":          # replays as the same failure
            from jsbcub.trim import TrimError
            with pytest.raises(TrimError):
                run_scenario(sc, None, on_divergence="report")
            continue
        res = run_scenario(sc, None, on_divergence="report")
        assert res["diverged"] == sample["diverged"]
        if res["diverged"]:
            continue
        for k, v in sample["metrics"]["theta"].items():
            if k == "max_abs_error":        # the sampler's own (montecarlo._add_max_errors)
                continue
            got = res["metrics"]["theta"][k]
            assert (got is None) == (v is None), k
            if v is not None:
                assert got == pytest.approx(v, rel=1e-12, abs=1e-15), k
        flown += 1
    assert flown >= 1


def test_wilson_interval_covers_the_true_probability() -> None:
    """Synthetic Bernoulli trials: the 95 % Wilson interval holds the true p in about 95 %
    of repetitions (>= 93 % over 4000, the binomial spread of the coverage is 0.35 %)."""
    rng = np.random.default_rng(2024)
    for p, n in ((0.3, 40), (0.05, 200), (0.9, 25)):
        k = rng.binomial(n, p, size=4000)
        cover = np.mean([lo <= p <= hi for lo, hi in (wilson_interval(int(x), n) for x in k)])
        assert cover >= 0.93, (p, n, cover)
    lo, hi = wilson_interval(0, 10)
    assert lo == pytest.approx(0.0, abs=0.0) and 0.2 < hi < 0.35     # exactly 0 at k = 0
    assert wilson_interval(10, 10)[1] == pytest.approx(1.0, abs=0.0)
    with pytest.raises(ValueError):
        wilson_interval(3, 0)


def test_paired_bootstrap_interval() -> None:
    rng = np.random.default_rng(1)
    n = 400
    a = [{"index": i, "metrics": {"itae": float(x)}, "diverged": False}
         for i, x in enumerate(rng.normal(1.5, 1.0, n))]
    b = [{"index": i, "metrics": {"itae": float(x["metrics"]["itae"] - d)}, "diverged": False}
         for i, (x, d) in enumerate(zip(a, rng.normal(0.5, 1.0, n), strict=True))]
    r = paired_comparison(a, b, "itae", seed=3)
    lo, hi = r["ci95"]
    assert lo < 0.5 < hi and lo < r["mean_diff"] < hi
    # the interval of a mean of n unit-variance differences is about 2 * 1.96 / sqrt(n) wide
    assert hi - lo == pytest.approx(2 * 1.96 / math.sqrt(n), rel=0.2)
    assert paired_comparison(a, b, "itae", seed=3) == r             # seeded
    b[0]["diverged"] = True
    assert paired_comparison(a, b, "itae")["dropped"] == 1
    same = paired_comparison(a, a, "itae")
    assert same["ci95"] == pytest.approx([0.0, 0.0], abs=1e-15)


def test_scenario_parameters_table_is_strict(tmp_path: Path) -> None:
    from jsbcub.errors import ScenarioError
    from jsbcub.scenario import load_scenario
    p = tmp_path / "s.toml"
    p.write_text(SHORT + "[parameters]\nmass_scale = 1.02\nweight = 3.0\n")
    with pytest.raises(ScenarioError, match="weight"):
        load_scenario(p)
    p.write_text(SHORT + "[parameters]\nmass_scale = 3.0\n")
    with pytest.raises(ScenarioError, match="mass_scale"):
        load_scenario(p)


@pytest.mark.parametrize("argv, text", [
    (["--samples", "0", "--seed", "1"], "samples"),
    (["--samples", "nan", "--seed", "1"], "integer"),
    (["--samples", "2", "--seed", "1", "--controllers", "nope"], "controllers"),
])
def test_cli_bad_input_exits_2(argv: list[str], text: str, capsys: pytest.CaptureFixture
                               ) -> None:
    from jsbcub.cli import main
    with pytest.raises(SystemExit) as e:
        code = main(["montecarlo", "pitch_step", *argv])
        raise SystemExit(code)
    assert e.value.code == 2
    err = capsys.readouterr().err.strip()
    assert text in err and len(err.splitlines()) == 1


def test_cli_unknown_scenario_and_unwritable_out(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture) -> None:
    from jsbcub.cli import main
    assert main(["montecarlo", "no_such_scenario", "--samples", "2", "--seed", "1"]) == 2
    assert "no_such_scenario" in capsys.readouterr().err
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["montecarlo", "pitch_step", "--samples", "2", "--seed", "1",
                 "--out", str(f / "sub")]) == 2
    err = capsys.readouterr().err.strip()
    assert "file" in err and len(err.splitlines()) == 1
    assert main(["montecarlo", "pitch_step", "--samples", "2", "--seed", "1",
                 "--aircraft", "nope"]) == 2
    assert "nope" in capsys.readouterr().err


def test_histograms_of_nearly_equal_values_are_drawn(tmp_path):
    """A metric whose samples differ by a few ulps (the twin's pitch step, seed 1: numpy
    refused to bin it and the run ended with an error after flying) still gets its panel."""
    import numpy as np

    from jsbcub.montecarlo_plots import _hist_range
    v = np.array([1.0, 1.0 + 2e-16, 1.0 + 4e-16])
    lo, hi = _hist_range(v)
    assert lo < 1.0 and hi > 1.0 + 4e-16
    assert _hist_range(np.array([0.0, 1.0])) is None
    mc = run_montecarlo("pitch_step", 2, 1, aircraft="j3cub_geometry", backend="serial",
                        out=tmp_path / "mc")
    assert mc.complete and (tmp_path / "mc" / "metrics.png").stat().st_size > 0


def test_cli_aircraft_both_runs_each_aircraft(tmp_path, capsys):
    """--aircraft both: one run per aircraft on the same seeds, into --out/NAME, the JSON
    keyed by aircraft (the parameter draws differ: each aircraft's own ranges)."""
    import json

    from jsbcub.cli import main
    assert main(["montecarlo", "pitch_step", "--samples", "2", "--seed", "1", "--aircraft",
                 "both", "--workers", "0", "--out", str(tmp_path / "mc"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d["aircraft"]) == {"j3cub", "j3cub_geometry"}
    for ac, js in d["aircraft"].items():
        assert js["run"]["aircraft"] == ac and js["samples"] == 2
        assert (tmp_path / "mc" / ac / "samples.json").is_file()
