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
    assert set(d) == TRIM_KEYS | {"provenance"}
    assert set(d["residuals"]) == RESIDUAL_KEYS
    assert d["airspeed_mps"] == pytest.approx(16.0, abs=1e-9)
    assert d["altitude_m"] == pytest.approx(100.0, abs=1e-9)


def test_linearize_json_has_full_longitudinal_and_lateral_models(capsys):
    d = run_json(capsys, "linearize", "--json")
    assert set(d) == {"states", "inputs", "A", "B", "longitudinal", "lateral", "provenance"}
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
    for name in ("free_flight.csv", "free_flight.png", "summary.json", "provenance.json"):
        assert (tmp_path / name).stat().st_size > 0
    header = (tmp_path / "free_flight.csv").read_text().splitlines()[0].split(",")
    assert header[:4] == ["t_s", "x_n_m", "y_e_m", "z_d_m"]
    assert "summary.json" in capsys.readouterr().out


@pytest.mark.parametrize("argv", [["trim", "--airspeed", "abc"], ["nosuchcommand"]])
def test_bad_arguments_are_rejected(argv):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2


# -- uniform command line ---------------------------------------------------------------------
def _provenance_ok(p: dict) -> None:
    assert {"jsbcub", "git", "versions", "command", "date", "scenario", "seeds"} <= set(p)
    assert p["command"].startswith("jsbcub ")


def test_version_prints_the_package_version(capsys):
    from jsbcub import __version__
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0
    assert capsys.readouterr().out.strip() == f"jsbcub {__version__}"


def test_json_outputs_carry_provenance_with_the_command_line(capsys):
    d = run_json(capsys, "modes", "--json", "--altitude", "120")
    _provenance_ok(d["provenance"])
    assert d["provenance"]["command"] == "jsbcub modes --json --altitude 120"


def test_main_json_prints_one_json_object_and_no_tables(tmp_path, capsys):
    d = run_json(capsys, "main", "--duration", "1", "--json", "--out", str(tmp_path))
    assert set(d) == {"trim", "modes", "free_flight", "files", "provenance"}
    _provenance_ok(d["provenance"])
    assert d["provenance"]["wall_s"] > 0 and "wall_s" not in d["free_flight"]
    assert d["free_flight"]["duration_s"] == pytest.approx(1.0)
    saved = json.loads((tmp_path / "summary.json").read_text())
    assert saved == d


def test_negative_numbers_in_exponent_form_are_values(capsys):
    d = run_json(capsys, "trim", "--json", "--altitude", "-1e2")
    assert d["altitude_m"] == pytest.approx(-100.0)


@pytest.mark.parametrize("argv, names", [
    (["trim", "--altitude", "-2e3"], ("--altitude", "-100..5000 m")),
    (["trim", "--altitude", "inf"], ("--altitude", "finite")),
    (["trim", "--airspeed", "-1.5e1"], ("--airspeed", "> 0")),
    (["main", "--duration", "1e9"], ("--duration", "3600")),
    (["fly", "x.toml", "--turbulence", "-3"], ("--turbulence", "0..")),
])
def test_out_of_range_values_are_one_line_errors(capsys, argv, names):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert all(n in err for n in names), err


def test_turbulence_means_the_same_on_fly_compare_and_anfis_fly():
    from jsbcub.cli import build_parser
    p = build_parser()
    for argv, absent, const in ((["fly", "a.toml"], None, True),
                                (["compare", "pitch"], None, 11),
                                (["anfis", "fly", "pitch"], None, True)):
        assert p.parse_args(argv).turbulence is absent
        assert p.parse_args([*argv, "--turbulence"]).turbulence == const
        assert p.parse_args([*argv, "--turbulence", "7"]).turbulence == 7


def _parsers(p):
    import argparse
    yield p
    for a in p._actions:
        if isinstance(a, argparse._SubParsersAction):
            for sp in a.choices.values():
                yield from _parsers(sp)


def test_every_option_of_every_command_has_help():
    import argparse

    from jsbcub.cli import build_parser
    missing = [f"{sp.prog} {a.option_strings or a.dest}" for sp in _parsers(build_parser())
               for a in sp._actions
               if not isinstance(a, argparse._SubParsersAction) and not a.help]
    assert missing == []


@pytest.mark.parametrize("cmd", [["tune"], ["compare"], ["fly"], ["main"], ["validate"],
                                 ["build-aircraft"], ["anfis", "train"], ["anfis", "fly"]])
def test_help_is_the_commands_own(capsys, cmd):
    with pytest.raises(SystemExit) as e:
        main([*cmd, "--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: jsbcub {' '.join(cmd)} ")
    assert "--out" in out


def test_fly_out_is_exactly_the_folder_given(tmp_path, capsys):
    from jsbcub.resources import scenarios_dir
    out = tmp_path / "exact"
    assert main(["fly", str(scenarios_dir() / "pitch_step.toml"), "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["flight.csv", "flight.png",
                                                     "metrics.json", "provenance.json"]
