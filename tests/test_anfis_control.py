"""ANFIS controllers (thesis ch. 7): data recorded from the classical autopilot, split by
flight and reproducible from a seed; the trained pitch controller flown on JSBSim; the
`jsbcub anfis` command; unknown names."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from jsbcub.anfis import ANFIS
from jsbcub.anfis.control import (
    MODELS_DIR,
    SPECS,
    build_anfis_loop,
    models_dir,
)
from jsbcub.anfis.data import Dataset, record_dataset, training_turbulence_seed
from jsbcub.anfis.train import scenario_dict
from jsbcub.cli import main
from jsbcub.scenario import ScenarioError, parse_scenario, run_scenario

# Measured on the committed pitch model (0.087 rad step, 15 m/s, 150 m, no turbulence):
# settling 0.76 s, overshoot 5.2 %, RMS error 0.0128 rad (the teacher: the same).
PITCH_SETTLE_MAX_S = 1.0
PITCH_OVERSHOOT_MAX_PCT = 8.0
PITCH_RMS_MAX_RAD = 0.016


@pytest.fixture(scope="module")
def tiny_lateral():
    """Two 3 s flights of the variant-2 recipe (turbulence, surface injection, both roll
    modes), seed 3, recorded twice."""
    kw = {"seed": 3, "n_flights": 2, "flight_duration_s": 3.0}
    return record_dataset("lateral_yaw_rudder", **kw), record_dataset("lateral_yaw_rudder", **kw)


def test_training_and_checking_sets_share_no_flight(tiny_lateral):
    ds, _ = tiny_lateral
    train, check = set(ds.train_flights), set(ds.check_flights)
    assert train and check and not train & check
    assert train | check == set(np.unique(ds.flight).tolist())
    for split, flights in (("train", train), ("check", check)):
        assert set(np.unique(ds.flight[ds.rows(split)]).tolist()) == flights


@pytest.mark.parametrize("name", list(SPECS))
def test_committed_datasets_are_split_by_flight_and_match_their_hash(name):
    ds = Dataset.load(MODELS_DIR / "data" / f"{name}.npz")     # checks the SHA-256
    assert not set(ds.train_flights) & set(ds.check_flights)
    assert len(ds.check_flights) >= 3
    flights = ds.provenance["flights"]
    assert {f["split"] for f in flights if f["id"] in ds.check_flights} == {"check"}
    # every recorded turbulence seed is a training seed, never one of the evaluation seeds
    seeds = {f["turbulence"]["seed"] for f in flights if f["turbulence"]}
    assert seeds and all(s >= 100_000 for s in seeds)
    doc = json.loads((MODELS_DIR / f"{name}.json").read_text())
    assert doc["provenance"]["data_sha256"] == ds.provenance["npz_sha256"]


def test_a_dataset_with_a_flight_in_both_sets_is_rejected(tiny_lateral):
    ds, _ = tiny_lateral
    prov = dict(ds.provenance, check_flights=[0, 1])
    with pytest.raises(ValueError, match="both the training and the checking set"):
        Dataset(ds.X, ds.Y, ds.flight, ds.time_s, ds.features, ds.targets, prov)


def test_recorded_data_reproduce_bit_for_bit_from_the_same_seed(tiny_lateral, tmp_path):
    a, b = tiny_lateral
    assert any(f["turbulence"] for f in a.provenance["flights"])   # the seeded parts ran
    for k in ("X", "Y", "flight", "time_s"):
        assert np.array_equal(getattr(a, k), getattr(b, k))
    assert a.provenance["flights"] == b.provenance["flights"]
    pa, pb = a.save(tmp_path / "a" / "d.npz"), b.save(tmp_path / "b" / "d.npz")
    assert hashlib.sha256(pa.read_bytes()).digest() == hashlib.sha256(pb.read_bytes()).digest()
    with np.load(pa, allow_pickle=False) as z:
        assert list(z["features"]) == list(a.features)
    other = record_dataset("lateral_yaw_rudder", seed=4, n_flights=2, flight_duration_s=3.0)
    assert not np.array_equal(other.X, a.X)
    assert training_turbulence_seed(3, 1) != training_turbulence_seed(4, 1)


def _pitch_step(directory=None) -> dict:
    sc = parse_scenario(scenario_dict("pitch", "pitch_step"))
    if directory is None:
        return run_scenario(sc)
    with models_dir(directory):
        return run_scenario(sc)


def _tracks(r: dict) -> bool:
    m = r["metrics"]["theta"]
    return (not r["diverged"] and m["settling_time_s"] is not None
            and m["settling_time_s"] <= PITCH_SETTLE_MAX_S
            and m["overshoot_pct"] <= PITCH_OVERSHOOT_MAX_PCT
            and m["rms_error"] <= PITCH_RMS_MAX_RAD)


def test_trained_pitch_anfis_tracks_the_0_087_rad_step_on_jsbsim():
    r = _pitch_step()
    assert r["scenario"] == "anfis_pitch_pitch_step"
    assert _tracks(r), r["metrics"]


def test_pitch_step_bound_fails_with_the_model_outputs_zeroed(tmp_path):
    doc = json.loads((MODELS_DIR / "pitch.json").read_text())
    model = doc["outputs"][0]["model"]
    model["consequent"] = np.zeros_like(np.array(model["consequent"])).tolist()
    (tmp_path / "pitch.json").write_text(json.dumps(doc))
    r = _pitch_step(tmp_path)
    assert not r["diverged"]
    assert not _tracks(r), r["metrics"]


def test_committed_pitch_model_imitates_its_teacher_to_round_off():
    doc = json.loads((MODELS_DIR / "pitch.json").read_text())
    res = doc["provenance"]["results"]["elevator"]
    assert res["check_rmse"] < 1e-9 * res["target_rms"]
    assert ANFIS.from_dict(doc["outputs"][0]["model"]).n_rules == 27


def test_cli_trains_and_flies_pitch_on_a_small_budget(tmp_path, capsys):
    argv = ["anfis", "train", "pitch", "--epochs", "2", "--flights", "2", "--duration", "4",
            "--out", str(tmp_path), "--json"]
    assert main(argv) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["recorded"] and res["epochs"] == 2
    assert sorted(Path(f).name for f in res["plots"]) == [
        "elevator_mfs.png", "elevator_surface.png", "elevator_training.png"]
    assert all(Path(f).stat().st_size > 5000 for f in res["plots"])    # Figs 7.7-7.10
    el = res["outputs"]["elevator"]
    assert el["n_train"] > 0 and el["n_check"] > 0
    assert math.isfinite(el["train_rmse"]) and math.isfinite(el["check_rmse"])
    prov = json.loads((tmp_path / "pitch.json").read_text())["provenance"]
    assert {"data_sha256", "seed", "epochs", "date", "git", "results"} <= set(prov)
    assert main(argv) == 0                              # the same recipe: data reused
    assert not json.loads(capsys.readouterr().out)["recorded"]
    assert main(["anfis", "fly", "pitch", "--models-dir", str(tmp_path), "--json"]) == 0
    fl = json.loads(capsys.readouterr().out)
    assert not fl["diverged"] and fl["loops"][0] == "anfis:pitch"
    assert fl["metrics"]["theta"]["rms_error"] < 0.05


def test_unknown_anfis_name_lists_the_available_ones(capsys, reference):
    assert main(["anfis", "fly", "nosuch"]) == 2
    err = capsys.readouterr().err
    assert "nosuch" in err and all(n in err for n in SPECS)
    _, tr, _, _ = reference
    with pytest.raises(ValueError, match="available: pitch, lateral_bank_sideslip"):
        build_anfis_loop("nosuch", tr)


def test_untrained_controller_says_how_to_train_it(tmp_path, reference):
    _, tr, _, _ = reference
    with models_dir(tmp_path), pytest.raises(FileNotFoundError,
                                             match="jsbcub anfis train pitch"):
        build_anfis_loop("pitch", tr)


def test_scenario_loop_names_resolve_anfis_and_the_error_names_the_form():
    sc = parse_scenario(scenario_dict("lateral_roll_sideslip", "heading_step"))
    assert sc.loops[:3] == ["heading_hold", "anfis:lateral_roll_sideslip", "yaw_damper"]
    bad = {"name": "x", "duration_s": 1.0, "controller": {"loops": ["pitch_pid"]}}
    with pytest.raises(ScenarioError, match=r"pitch_attitude_pid.*anfis:<name>"):
        parse_scenario(bad)


def test_a_controller_file_with_a_wrong_field_is_rejected_naming_it(tmp_path, reference):
    _, tr, _, _ = reference
    doc = json.loads((MODELS_DIR / "pitch.json").read_text())
    doc["outputs"][0]["inputs"] = ["e_theta_w", "q", "int_e_theta"]
    (tmp_path / "pitch.json").write_text(json.dumps(doc))
    with models_dir(tmp_path), pytest.raises(ValueError, match=r"outputs\[0\]"):
        build_anfis_loop("pitch", tr)
