"""The command line's JSON contract and its error messages."""

from __future__ import annotations

import json

import pytest

from jsbcub.cli import main

TRIM_KEYS = {"airspeed_mps", "altitude_m", "alpha_rad", "theta_rad", "throttle", "elevator_rad",
             "aileron_rad", "rudder_rad", "thrust_n", "lift_n", "drag_n", "rpm", "residuals"}
RESIDUAL_KEYS = {"udot_mps2", "vdot_mps2", "wdot_mps2", "pdot_radps2", "qdot_radps2",
                 "rdot_radps2"}


def run_json(capsys, *argv: str) -> dict:
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


def test_trim_json_has_exactly_the_documented_keys(capsys):
    d = run_json(capsys, "trim", "--json", "--airspeed", "16", "--altitude", "100")
    assert set(d) == TRIM_KEYS
    assert set(d["residuals"]) == RESIDUAL_KEYS
    assert d["airspeed_mps"] == pytest.approx(16.0, abs=1e-9)
    assert d["altitude_m"] == pytest.approx(100.0, abs=1e-9)


def test_linearize_json_has_full_longitudinal_and_lateral_models(capsys):
    d = run_json(capsys, "linearize", "--json")
    assert set(d) == {"states", "inputs", "A", "B", "longitudinal", "lateral"}
    assert len(d["A"]) == 12 and len(d["A"][0]) == 12 and len(d["B"][0]) == 4
    assert d["longitudinal"]["states"] == ["u", "w", "q", "theta"]
    assert d["lateral"]["inputs"] == ["aileron", "rudder"]
    assert set(d["lateral"]) == {"states", "inputs", "A", "B"}


def test_modes_json_lists_the_five_modes(capsys):
    d = run_json(capsys, "modes", "--json")
    names = [m["name"] for m in d["modes"]]
    assert sorted(names) == sorted(["short_period", "phugoid", "roll", "spiral",
                                    "dutch_roll"])
    for m in d["modes"]:
        assert set(m) == {"name", "eigenvalue", "wn_radps", "zeta", "period_s",
                          "time_constant_s"}
        # jsbcub.modes calls a root real (no period) below |imag| = 1e-9 rad/s
        assert (m["period_s"] is None) == (abs(m["eigenvalue"][1]) <= 1e-9)
    assert len(d["effectiveness"]) == 5


def test_impossible_trim_exits_with_a_message(capsys):
    assert main(["trim", "--airspeed", "5"]) == 2
    assert "stall" in capsys.readouterr().err


def test_main_job_writes_log_plot_and_summary(tmp_path, capsys):
    assert main(["main", "--duration", "5", "--out", str(tmp_path)]) == 0
    for name in ("free_flight.csv", "free_flight.png", "summary.json"):
        assert (tmp_path / name).stat().st_size > 0
    header = (tmp_path / "free_flight.csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["time_s", "x_N", "y_E", "z_D"]
    assert "summary.json" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [["trim", "--airspeed", "abc"], ["nosuchcommand"]])
def test_bad_arguments_are_rejected(argv):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
