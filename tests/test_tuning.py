"""Single-axis loops on JSBSim (chapter-6 comparison), their GA tuning and the CLI."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from jsbcub.cli import main
from jsbcub.ga import CHECKPOINT_NAME, CheckpointError
from jsbcub.tuning import (
    AXES,
    TUNED_DIR,
    AxisCost,
    ControllerSpec,
    classic_spec,
    evaluate_controller,
    gains_from_genes,
    load_tuned,
    run_tuning,
    thesis_specs,
)


def test_a_flight_depends_only_on_its_genes():
    """Bit-identical costs whatever ran before in the process: what makes every backend
    give the same GA run."""
    c = AxisCost("pitch")
    x = np.array([2.28, 7.6, 0.171])
    a = c(x)
    c(np.array([30.0, 60.0, 3.0]))
    assert c(x) == a
    assert math.isfinite(a)


@pytest.mark.parametrize("axis", list(AXES))
def test_negative_gains_stabilise_every_axis_and_positive_ones_do_not(axis):
    """The airframe's sign (surface = +PID(error)) for all three surfaces: our classic PID,
    gains negative as stored, reaches the 0.087 rad step; the GA's genes are the magnitudes
    (gains = -genes), and the same gains with the other sign run away from the step."""
    spec = classic_spec(AXES[axis])
    assert spec.kp < 0 and spec.ki < 0 and spec.kd < 0
    good = evaluate_controller(axis, spec)
    assert not good["diverged"]
    assert good["settling_min"] > 0.05 and good["settling_max"] < 0.11   # about 0.087 rad
    genes = np.array([-spec.kp, -spec.ki, -spec.kd])
    assert gains_from_genes(genes) == pytest.approx((spec.kp, spec.ki, spec.kd), abs=0)
    c = AxisCost(axis)
    assert c(-genes) > 5 * c(genes)


def _small(tmp_path: Path, **kw):
    opts = dict(pop=4, gens=2, seed=3, workers=1, run_dir=tmp_path / "run",
                out_dir=tmp_path / "tuned", progress=False)
    opts.update(kw)
    return run_tuning("pitch", "pid", **opts)


def test_tuning_killed_and_resumed_ends_as_an_uninterrupted_run(tmp_path):
    full = _small(tmp_path / "a")
    part = _small(tmp_path / "b", stop_after=1)
    assert not part["completed"] and not (tmp_path / "b" / "tuned").exists()
    resumed = _small(tmp_path / "b", resume=True)
    assert resumed["completed"]
    assert resumed["controller"] == full["controller"]
    assert resumed["best_cost"] == full["best_cost"]
    saved = json.loads((tmp_path / "a" / "tuned" / "pitch_pid.json").read_text())
    assert saved["provenance"]["seed"] == 3
    assert saved["provenance"]["budget"]["pop"] == 4
    assert {"date", "git", "jsbcub", "objective", "ga_config", "versions", "command"} <= \
        set(saved["provenance"])
    assert saved["verified_nonlinear"]["itae"] == pytest.approx(saved["best_cost"])


def test_process_pool_and_dask_give_the_serial_run_on_jsbsim(tmp_path):
    serial = _small(tmp_path / "s")
    pool = _small(tmp_path / "p", workers=2)
    dask = _small(tmp_path / "d", workers=2, backend="dask")
    assert (pool["provenance"]["backend"], dask["provenance"]["backend"]) == ("process",
                                                                             "dask")
    for other in (pool, dask):
        assert other["controller"] == serial["controller"]
        assert other["best_cost"] == serial["best_cost"]


@pytest.mark.parametrize("argv, match", [
    (["--bounds", "5", "-5"], "low 5.0 > high -5.0"),
    (["--pop", "1"], "pop_size must be an integer >= 2"),
    (["--objective", "itea"], "unknown objective 'itea'; valid objectives"),
    (["--scheduler", "tcp://127.0.0.1:9", "--scheduler-timeout", "1"],
     "cannot reach Dask scheduler tcp://127.0.0.1:9"),
    (["--scheduler", "http://x:1"], "tcp://"),
    (["--controller", "fuzzy-pid"], "run: the checkpoint is of another run (controller"),
    (["--objective", "iae"], "objective: checkpoint 'itae', requested 'iae'"),
    (["--bounds", "-1e6", "1e6"], "valid: |bound| <= 10000"),
])
def test_bad_tuning_input_is_named_and_leaves_the_checkpoint_intact(tmp_path, capsys,
                                                                    argv, match):
    _small(tmp_path, stop_after=0)
    ck = tmp_path / "run" / CHECKPOINT_NAME
    before = ck.read_bytes()
    rc = main(["tune", "pitch", "--resume", str(tmp_path / "run"), "--pop", "4", "--gens",
               "2", "--seed", "3", "--quiet", *argv])
    assert rc == 2
    assert match in capsys.readouterr().err
    assert ck.read_bytes() == before


def test_a_fresh_run_refuses_to_overwrite_a_checkpoint(tmp_path):
    _small(tmp_path, stop_after=0)
    with pytest.raises(CheckpointError, match="--resume"):
        _small(tmp_path)


def test_compare_json_has_the_rows_of_the_issue(capsys):
    assert main(["compare", "roll", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["loop"] == "roll"
    labels = [r["controller"] for r in res["rows"]]
    assert {"fuzzy_pid", "classic_pid", "thesis_classic_pid"} <= set(labels)
    for r in res["rows"]:
        assert {"controller", "rise_time_s", "settling_time_s", "overshoot_pct",
                "peak_time_s", "itae", "doublet_rms"} <= set(r)
        assert not r["diverged"]
    th = next(r for r in res["rows"] if r["controller"] == "thesis_classic_pid")
    assert th["thesis"]["overshoot_pct"] == pytest.approx(5.21)


TURBULENCE_SEEDS = range(11, 16)
FUZZY_GA_BEATS_CLASSIC = {"pitch": (True, False), "roll": (False, True), "yaw": (True, True)}
"""The documented outcome (README, controllers/tuned/comparison.md) of the GA-tuned fuzzy
PID against our classic PID, step ITAE (calm air, mean over moderate-turbulence seeds
11-15): the thesis's ordering holds on yaw in both; on pitch in calm air only (in turbulence
its gain adaptation, tuned in calm air, chases the gusts: 0.0260 vs 0.0235); on roll in
turbulence only (in calm air our classic PID is already at the loop's ITAE optimum, the GA
PID ends 0.7 % above it, and the adaptation adds 22 %)."""


@pytest.mark.parametrize("axis", list(AXES))
def test_committed_tuned_controllers_reproduce_and_rank_as_documented(axis):
    """controllers/tuned/ re-flown now: the GA's recorded ITAE again (same code, same
    numbers), the GA beating the hand-set fuzzy PID and the thesis's classic PID, and the
    GA-tuned fuzzy PID against our classic PID as documented."""
    missing = [k for k in ("fuzzy-pid", "pid") if load_tuned(axis, k, TUNED_DIR) is None]
    if missing:
        pytest.fail(f"controllers/tuned/{axis}_*.json missing for {missing}: run jsbcub tune "
                    f"{axis} --controller {missing[0]} --seed 1")
    fuzzy, rec = load_tuned(axis, "fuzzy-pid", TUNED_DIR)
    calm = evaluate_controller(axis, fuzzy)
    assert calm["itae"] == pytest.approx(rec["best_cost"], rel=1e-9)
    ax = AXES[axis]
    classic = classic_spec(ax)
    hand = ControllerSpec("fuzzy_pid", "fuzzy-pid", classic.kp, classic.ki, classic.kd)
    thesis = thesis_specs(ax)[0]
    assert calm["itae"] < evaluate_controller(axis, hand)["itae"]
    assert load_tuned(axis, "pid", TUNED_DIR)[1]["best_cost"] < \
        evaluate_controller(axis, thesis)["itae"]
    beats_calm, beats_turb = FUZZY_GA_BEATS_CLASSIC[axis]
    assert (calm["itae"] < evaluate_controller(axis, classic)["itae"]) == beats_calm
    f_t, c_t = (np.mean([evaluate_controller(axis, s, turbulence_seed=k)["itae"]
                         for k in TURBULENCE_SEEDS]) for s in (fuzzy, classic))
    assert (f_t < c_t) == beats_turb


def test_anfis_pitch_flies_the_comparison_like_its_teacher():
    from jsbcub.anfis.control import build_anfis_loop
    from jsbcub.compare import compare_loop
    from jsbcub.tuning import _flight
    res = compare_loop("pitch", extra=[("anfis_pitch", build_anfis_loop(
        "pitch", _flight(15.0, 150.0, "classical").trim))])
    rows = {r["controller"]: r for r in res["rows"]}
    an, cl = rows["anfis_pitch"], rows["classic_pid"]
    assert not an["diverged"]
    assert an["itae"] == pytest.approx(cl["itae"], rel=0.15)
    assert an["doublet_rms"] == pytest.approx(cl["doublet_rms"], rel=0.1)


def test_tuning_bounds_default_to_the_loop_and_accept_the_thesis_or_numbers():
    from jsbcub.ga import THESIS_BOUNDS, THESIS_INIT_BOUNDS
    from jsbcub.tuning import LOOP_BOUNDS, tuning_config
    cfg = tuning_config("roll", "pid")
    assert cfg.bounds == LOOP_BOUNDS["roll"] == cfg.init_bounds
    th = tuning_config("roll", "pid", bounds="thesis")
    assert (th.bounds, th.init_bounds) == (THESIS_BOUNDS, THESIS_INIT_BOUNDS)
    six = tuning_config("yaw", "fuzzy-pid", bounds=(0, 1, 0, 2, 0, 3))
    assert six.bounds == ((0, 1), (0, 2), (0, 3))
    with pytest.raises(ValueError, match="3 numbers given"):
        tuning_config("yaw", "pid", bounds=(0, 1, 2))
    with pytest.raises(ValueError, match="unknown loop 'elevator'; valid loops: pitch"):
        tuning_config("elevator", "pid")
    with pytest.raises(ValueError, match="unknown controller 'lqr'; valid: pid, fuzzy-pid"):
        tuning_config("pitch", "lqr")


def test_a_controller_kind_is_one_registration(monkeypatch):
    """A new controller kind is one factory and one register_controller line: the spec
    validates against the registry and builds through it; a kind cannot be registered
    twice; the built-in kinds build the classes they name."""
    from jsbcub import axes
    from jsbcub.controllers.fuzzy_pid import FuzzyPID
    from jsbcub.controllers.pid import PID
    monkeypatch.setattr(axes, "CONTROLLER_BUILDERS", dict(axes.CONTROLLER_BUILDERS))
    with pytest.raises(ValueError, match="unknown controller 'p-only'"):
        axes.ControllerSpec("x", "p-only", -1.0, 0.0, 0.0)
    axes.register_controller("p-only", lambda spec, axis: PID(spec.kp, lo=-axis.limit_rad,
                                                               hi=axis.limit_rad))
    c = axes.ControllerSpec("x", "p-only", -2.0, 0.0, 0.0).build(AXES["pitch"])
    assert isinstance(c, PID) and c.kp == pytest.approx(-2.0, abs=0) and c.ki == 0.0
    with pytest.raises(ValueError, match="registered already"):
        axes.register_controller("pid", lambda spec, axis: None)
    ax = AXES["roll"]
    assert isinstance(axes.ControllerSpec("a", "pid", -1.0, -1.0, -0.1).build(ax), PID)
    assert isinstance(axes.ControllerSpec("b", "fuzzy-pid", -1.0, -1.0, -0.1).build(ax),
                      FuzzyPID)
