"""Thesis chapter 5 scenarios flown on the nonlinear model with our designed gains, and the
scenario file contract."""

from __future__ import annotations

import json
import math

import pytest

from jsbcub.cli import main
from jsbcub.resources import scenarios_dir
from jsbcub.scenario import ScenarioError, load_scenario, parse_scenario, run_scenario

SCEN = scenarios_dir()


def fly(name: str, **kw) -> dict:
    return run_scenario(load_scenario(SCEN / f"{name}.toml"), **kw)


def test_pitch_step_settles_within_1_5_s_with_at_most_10_percent_overshoot():
    r = fly("pitch_step")
    m = r["metrics"]["theta"]
    assert not r["diverged"]
    assert m["settling_time_s"] <= 1.5
    assert m["overshoot_pct"] <= 10.0


def test_thesis_pitch_pid_flown_on_our_model_overshoots_more_than_our_design():
    sc = load_scenario(SCEN / "pitch_step.toml")
    sc.gains = "thesis"
    thesis = run_scenario(sc)["metrics"]["theta"]
    ours = fly("pitch_step")["metrics"]["theta"]
    assert thesis["overshoot_pct"] > ours["overshoot_pct"]


def test_altitude_ramp_tracks_within_2_m_rms():
    r = fly("altitude_ramp")
    assert r["metrics"]["altitude"]["rms_error"] <= 2.0
    # the command returns to its start: no step, so no step metrics (not nonsense numbers)
    assert r["metrics"]["altitude"]["overshoot_pct"] is None


def test_altitude_error_of_150_m_settles_within_60_s_below_stall():
    r = fly("altitude_error_150")
    m = r["metrics"]["altitude"]
    assert m["settling_time_s"] is not None and m["settling_time_s"] <= 60.0
    assert r["max_alpha_deg"] < 14.0


def test_dutch_roll_damper_suppresses_the_yaw_oscillation():
    on = fly("dutch_roll_damper")["decay"]["r"]
    off = fly("dutch_roll_open")["decay"]["r"]
    assert on["decay_10pct_s"] < 0.7 * off["decay_10pct_s"]
    assert on["rms_first_3s"] < off["rms_first_3s"]
    assert on["half_cycle_ratio"] < 0.5 * off["half_cycle_ratio"]
    assert on["damping_estimate"] >= 0.45 > off["damping_estimate"]


def test_coordinated_90_deg_turn_keeps_sideslip_small_and_does_not_overshoot():
    r = fly("heading_90")
    assert r["max_abs_beta_deg"] <= 2.0
    assert r["metrics"]["heading"]["overshoot_pct"] * 90 / 100 <= 5.0   # deg


@pytest.mark.parametrize("bad,match", [
    ({"name": "x", "duration_s": 1, "nonsense": 1}, "nonsense"),
    ({"name": "x", "duration_s": -1}, "duration_s"),
    ({"name": "x", "duration_s": 1, "controller": {"loops": ["warp_drive"]}}, "warp_drive"),
    ({"name": "x", "duration_s": 1, "command": [{"signal": "theta", "type": "zigzag"}]},
     "zigzag"),
    ({"name": "x", "duration_s": 1, "command": [{"signal": "mach", "type": "step"}]},
     "mach"),
    ({"name": "x", "duration_s": 1, "command": [{"signal": "theta", "type": "step",
                                                  "value": 1.0}]}, "at_s"),
    ({"name": "x", "duration_s": 1, "controller": {"gains": "mine"}}, "mine"),
])
def test_invalid_scenario_names_the_bad_key_or_value(bad, match):
    with pytest.raises(ScenarioError, match=match):
        parse_scenario(bad)


def test_shipped_scenarios_all_parse():
    names = {p.stem for p in SCEN.glob("*.toml")}
    assert {"pitch_step", "altitude_ramp", "altitude_error_150", "heading_90",
            "dutch_roll_damper"} <= names
    for p in SCEN.glob("*.toml"):
        load_scenario(p)


def test_fly_cli_writes_log_plot_metrics_and_prints_json(tmp_path, capsys):
    assert main(["fly", str(SCEN / "pitch_step.toml"), "--out", str(tmp_path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["scenario"] == "pitch_step" and d["diverged"] is False
    assert set(d["metrics"]["theta"]) == {"rise_time_s", "settling_time_s", "overshoot_pct",
                                          "peak_time_s", "rms_error", "itae"}
    for f in ("flight.csv", "flight.png", "metrics.json", "provenance.json"):
        assert (tmp_path / f).stat().st_size > 0                          # --out exactly
    header = (tmp_path / "flight.csv").read_text().splitlines()[0].split(",")
    assert "wind_n_mps" in header and "ref_theta_rad" in header
    assert math.isfinite(d["metrics"]["theta"]["itae"])


@pytest.mark.parametrize("name", sorted(p.stem for p in SCEN.glob("*.toml")))
def test_every_scenario_flies_under_seeded_moderate_dryden_turbulence(name):
    """MIL-F-8785C moderate (W20 = 30 kt) Dryden turbulence, the scenario's seed."""
    r = fly(name, turbulence=True)
    assert r["diverged"] is False, r.get("error")
    assert r["max_alpha_deg"] < 14.0              # below the stall throughout


def test_same_turbulence_seed_gives_the_same_flight():
    a = fly("pitch_step", turbulence=True)["metrics"]["theta"]
    b = fly("pitch_step", turbulence=True)["metrics"]["theta"]
    assert a == b



def test_flight_path_hold_reaches_the_commanded_climb_angle():
    r = fly("flight_path_3deg")
    m = r["metrics"]["gamma"]
    assert m["overshoot_pct"] <= 15.0
    assert m["settling_time_s"] is not None and m["settling_time_s"] <= 10.0


def test_altitude_by_throttle_variant_recovers_a_20_m_error_holding_airspeed():
    r = fly("altitude_throttle_20")
    assert r["metrics"]["altitude"]["settling_time_s"] is not None
    assert r["metrics"]["altitude"]["settling_time_s"] <= 45.0
    assert r["metrics"]["airspeed"]["rms_error"] <= 1.0
