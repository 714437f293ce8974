"""The geometry twin aircraft/j3cub_geometry (issue 14 item 1): it loads, trims and has the
modes its geometry implies; --aircraft NAME on the commands; the renderer refactor leaves
j3cub.xml unchanged and the twin's files are what their sources render."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from jsbcub.airframe import load_airframe, render_aircraft_xml
from jsbcub.cli import main
from jsbcub.errors import InputError
from jsbcub.resources import aircraft_dir, aircraft_names

TWIN = "j3cub_geometry"
ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def twin():
    """The twin trimmed at the thesis point (15 m/s, 150 m), its linear model and modes."""
    from jsbcub.linearize import linearize
    from jsbcub.modes import analyse_modes
    from jsbcub.sim import Simulator
    from jsbcub.trim import trim
    sim = Simulator(aircraft=TWIN)
    tr = trim(sim, airspeed=15.0, altitude=150.0)
    return sim, tr, analyse_modes(linearize(sim, tr))


def test_twin_is_an_available_aircraft():
    assert TWIN in aircraft_names()


def test_twin_trims_level_at_the_thesis_point(twin):
    _, tr, _ = twin
    s = tr.summary()
    for k, v in s["residuals"].items():            # accelerations, m/s^2 and rad/s^2
        assert abs(v) < 1e-6, k
    assert s["lift_n"] == pytest.approx(5.4795 * 9.80665, rel=0.01)   # L = W (thrust tilt)
    assert abs(s["alpha_rad"]) < math.radians(3.0)
    # the stabiliser is rigged for zero elevator at this point: only the thrust line's
    # moment and the drag/thrust pair are left to trim
    assert abs(s["elevator_rad"]) < math.radians(1.0)
    assert 0.0 < s["throttle"] < 1.0


def test_twin_pitch_derivatives_and_short_period(twin):
    """AVL on the documented geometry (tail volume 0.49, CG at 25 % chord) gives a static
    margin of ~0.24, Cmalpha ~ -1.1, Cmq ~ -9.3 and a short period ~11 rad/s -- stiffer than
    the -0.1..-0.6, -6..-7 and 6-7 rad/s the issue expected (its note explains: those need
    the CG near 36 % chord or a smaller tail). The bands below are the physics of this
    geometry, not of the issue: static margin 0.10-0.35 (tail share with the wing's
    aerodynamic centre at the CG), Cmq between -6 and -12 (tail-volume damping, see the next
    test) and the short period between 8 and 14 rad/s, at most 75 % of the calibrated
    model's 17.6 rad/s (the whole point of the twin)."""
    _, _, ma = twin
    a = load_airframe(aircraft=TWIN)
    margin = -a["Cmalpha"] / a["CLalpha"]
    assert 0.10 < margin < 0.35
    assert -1.5 < a["Cmalpha"] < -0.5
    assert -12.0 < a["Cmq"] < -6.0
    sp = ma.modes["short_period"]
    assert 8.0 < sp.wn_radps < 14.0
    assert sp.wn_radps < 0.75 * 17.59
    assert 0.5 < sp.zeta < 1.0                      # well damped, as a tail this size gives


def test_twin_cmq_is_the_tail_volume_damping():
    """Cmq ~ -2 a_t V_H l_t / c (the tail's lift slope on its own area, from the lattice's
    isolated-tail run) plus a small wing part: within 25 %."""
    a = load_airframe(aircraft=TWIN)
    g = a.geometry
    vlm = json.loads((aircraft_dir() / TWIN / "vlm_results.json").read_text())
    a_t = vlm["cases"]["htail_alone"]["stability"]["dCL/dalpha"] * g["wing_area_m2"] \
        / g["htail_area_m2"]
    v_h = g["htail_area_m2"] * g["htail_arm_m"] / (g["wing_area_m2"] * g["mean_chord_m"])
    cmq_tail = -2.0 * a_t * v_h * g["htail_arm_m"] / g["mean_chord_m"]
    assert a["Cmq"] == pytest.approx(cmq_tail, rel=0.25)


def test_twin_lateral_modes_exist_and_are_stable(twin):
    _, _, ma = twin
    for name in ("roll", "spiral", "dutch_roll", "phugoid"):
        assert ma.modes[name].eigenvalue.real < 0.0, name
    assert ma.modes["dutch_roll"].period_s is not None


def test_thesis_sign_convention_holds_on_the_twin():
    a = load_airframe(aircraft=TWIN)
    assert a["Cmde"] < 0 and a["Clda"] < 0 and a["Cndr"] < 0
    assert a["Cnbeta"] > 0 and a["Clbeta"] < 0 and a["Clp"] < 0 and a["Cnr"] < 0


def test_j3cub_xml_is_what_the_renderer_gives_by_default():
    """The name-aware renderer with its defaults is the j3cub renderer (byte for byte)."""
    committed = (aircraft_dir() / "j3cub" / "j3cub.xml").read_text()
    assert render_aircraft_xml(load_airframe()) == committed


def test_renderer_name_sets_only_the_model_name_and_header():
    from jsbcub.airframe import _J3CUB_DESCRIPTION
    a = load_airframe()
    base = render_aircraft_xml(a)
    other = render_aircraft_xml(a, name="other", description="another header")
    assert 'fdm_config name="other"' in other and "another header" in other
    back = other.replace('fdm_config name="other"', 'fdm_config name="j3cub"').replace(
        "another header", _J3CUB_DESCRIPTION)
    assert back == base


def test_twin_xml_equals_its_render_from_the_committed_toml(tmp_path, capsys):
    assert main(["build-aircraft", "--aircraft", TWIN, "--out", str(tmp_path)]) == 0
    folder = aircraft_dir() / TWIN
    assert (tmp_path / f"{TWIN}.xml").read_text() == (folder / f"{TWIN}.xml").read_text()
    assert (tmp_path / "README.md").read_text() == (folder / "README.md").read_text()


def test_twin_toml_equals_its_render_from_the_committed_vlm_results(tmp_path):
    """scripts/build_geometry_twin.py --from-json (no AVL) reproduces every committed file."""
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "build_geometry_twin.py"),
                        "--from-json", "--out", str(tmp_path)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    folder = aircraft_dir() / TWIN
    for f in ("coefficients.toml", f"{TWIN}.xml", "README.md", "vlm_results.json"):
        assert (tmp_path / f).read_text() == (folder / f).read_text(), f


def test_twin_flight_controls_and_engine_are_j3cubs():
    for sub in ("Systems", "Engines"):
        mine = sorted(p.name for p in (aircraft_dir() / "j3cub" / sub).glob("*.xml"))
        theirs = sorted(p.name for p in (aircraft_dir() / TWIN / sub).glob("*.xml"))
        assert mine == theirs
        for n in mine:
            assert (aircraft_dir() / TWIN / sub / n).read_text() == \
                (aircraft_dir() / "j3cub" / sub / n).read_text(), \
                f"{sub}/{n}: run scripts/build_geometry_twin.py --from-json --install"


def test_trim_and_modes_take_aircraft(capsys):
    assert main(["trim", "--json", "--aircraft", TWIN]) == 0
    twin = json.loads(capsys.readouterr().out)
    assert main(["trim", "--json"]) == 0
    calibrated = json.loads(capsys.readouterr().out)
    # the two aircraft trim differently: the twin's drag is the un-calibrated build-up
    assert twin["drag_n"] > 1.3 * calibrated["drag_n"]
    assert main(["modes", "--json", "--aircraft", TWIN]) == 0
    d = json.loads(capsys.readouterr().out)
    assert json.dumps(d).count("short_period") >= 1


@pytest.mark.parametrize("argv", [["trim", "--aircraft", "no_such_plane"],
                                  ["modes", "--aircraft", "no_such_plane"],
                                  ["build-aircraft", "--aircraft", "no_such_plane"],
                                  ["fly", "pitch_step", "--out", "", "--aircraft",
                                   "no_such_plane"],
                                  ["compare", "pitch", "--aircraft", "no_such_plane"],
                                  ["tune", "pitch", "--gens", "1", "--aircraft",
                                   "no_such_plane"],
                                  ["validate", "doublets", "--aircraft", "no_such_plane"],
                                  ["aircraft-compare", "--aircraft", "no_such_plane"]])
def test_unknown_aircraft_exits_2_naming_the_valid_ones(capsys, argv):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "no_such_plane" in err and "j3cub" in err and TWIN in err


def test_compare_flies_the_chosen_aircraft():
    """The chapter-6 bench on the twin is a different aircraft: the same classic PID step
    overshoots differently (the twin's softer pitch)."""
    from jsbcub.axes import evaluate_controller, get_axis
    from jsbcub.compare import comparison_specs
    from jsbcub.tuning import TUNED_DIR
    ax = get_axis("pitch")
    spec = next(s for s, _ in comparison_specs(ax, TUNED_DIR) if s.label == "classic_pid")
    a = evaluate_controller(ax, spec)
    b = evaluate_controller(ax, spec, aircraft=TWIN)
    assert abs(a["overshoot_pct"] - b["overshoot_pct"]) > 1.0


def test_scenario_key_aircraft():
    from jsbcub.scenario import parse_scenario, run_scenario
    base = {"name": "hold", "duration_s": 0.5, "controller": {"loops": []}}
    assert parse_scenario(base).aircraft == "j3cub"
    sc = parse_scenario(base | {"aircraft": TWIN})
    assert sc.aircraft == TWIN
    res = run_scenario(sc)
    assert not res["diverged"]
    with pytest.raises(InputError, match="no_such_plane"):
        run_scenario(parse_scenario(base | {"aircraft": "no_such_plane"}))


def test_twins_table_holds_the_toml_values_and_the_modes():
    from jsbcub.twins import twins_markdown, twins_table
    d = twins_table()
    assert d["aircraft"] == ["j3cub", TWIN]
    row = {r["name"]: r for r in d["derivatives"]}
    for name in ("Cmalpha", "Cmq", "Cnbeta"):
        for ac in d["aircraft"]:
            assert row[name][ac] == pytest.approx(load_airframe(aircraft=ac)[name], rel=1e-12)
    sp = {m["name"]: m for m in d["modes"]}["short_period"]
    assert sp["j3cub"]["wn_radps"] == pytest.approx(sp["thesis"]["wn_radps"], rel=0.02)
    assert sp[TWIN]["wn_radps"] < 0.75 * sp["thesis"]["wn_radps"]
    md = twins_markdown(d)
    assert "| short_period |" in md and "`Cmalpha`" in md


# -- the autopilot adapted to the twin (controllers/classical_j3cub_geometry.json) ----------
def _fly_json(capsys, *argv: str) -> dict:
    capsys.readouterr()
    assert main(["fly", *argv, "--out", "", "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_adapted_pitch_loop_meets_the_step_requirement_on_the_twin(capsys):
    """j3cub's pitch PID overshoots the 0.087 rad step on the twin far past its 10 %
    (the twin's short period is ~0.6x j3cub's); the same design rules applied to the twin's
    linear model (scripts/design_classical.py --aircraft j3cub_geometry) meet settling
    <= 1.5 s and overshoot <= 10 % flown on JSBSim."""
    j3 = _fly_json(capsys, "pitch_step", "--aircraft", TWIN)["metrics"]["theta"]
    ad = _fly_json(capsys, "pitch_step", "--aircraft", TWIN, "--gains",
                   "classical_j3cub_geometry")["metrics"]["theta"]
    assert j3["overshoot_pct"] > 30.0
    assert ad["overshoot_pct"] <= 10.0
    assert ad["settling_time_s"] is not None and ad["settling_time_s"] <= 1.5


def test_adapted_design_is_recorded_for_the_twin():
    doc = json.loads((ROOT / "controllers" / "classical_j3cub_geometry.json").read_text())
    assert doc["provenance"]["aircraft"] == TWIN
    j3 = json.loads((ROOT / "controllers" / "classical.json").read_text())
    assert set(doc["loops"]) == set(j3["loops"])
    # designed on the twin's own linear model: its pitch PID differs from j3cub's
    kp, kp_j3 = (d["loops"]["pitch_attitude_pid"]["gains"]["kp"] for d in (doc, j3))
    assert abs(kp - kp_j3) > 0.1 * abs(kp_j3)


def test_fly_gains_rejects_an_unknown_set(capsys):
    with pytest.raises(SystemExit) as e:
        main(["fly", "pitch_step", "--gains", "nope", "--out", ""])
    assert e.value.code == 2
    assert "classical_j3cub_geometry" in capsys.readouterr().err


def test_montecarlo_gains_flies_the_adapted_autopilot(tmp_path):
    """--gains on a scenario's Monte Carlo: the run's identity names the gain set, the
    sample flies it (the twin's pitch step meets its requirement only with the adapted
    gains) and the worst samples' scenario files pin it."""
    from jsbcub.montecarlo import run_montecarlo
    runs = {g: run_montecarlo("pitch_step", 1, 0, uncertainty="none", aircraft=TWIN,
                              backend="serial", gains=g, out=tmp_path / g, worst=1)
            for g in ("classical", "classical_j3cub_geometry")}
    assert runs["classical_j3cub_geometry"].run["gains"] == "classical_j3cub_geometry"
    met = {g: mc.samples[0]["requirements"] for g, mc in runs.items()}
    assert met["classical_j3cub_geometry"] == {"theta_settling": True, "theta_overshoot": True}
    assert met["classical"]["theta_overshoot"] is False
    worst = list((tmp_path / "classical_j3cub_geometry" / "worst").glob("*.toml"))
    assert worst and 'gains = "classical_j3cub_geometry"' in worst[0].read_text()


@pytest.mark.parametrize("target,gains", [("pitch_step", "nope"), ("compare:pitch", "classical")])
def test_montecarlo_gains_bad_input_exits_2(capsys, tmp_path, target, gains):
    assert main(["montecarlo", target, "--samples", "1", "--seed", "0", "--gains", gains,
                 "--out", str(tmp_path / "mc")]) == 2
    assert "--gains" in capsys.readouterr().err
    assert not (tmp_path / "mc").exists()


def test_anfis_fly_takes_aircraft(capsys):
    """The ANFIS pitch controller (trained on j3cub) flown on the twin: the twin's slower,
    less damped short period makes the same controller overshoot far more."""
    out = {}
    for ac in ("j3cub", TWIN):
        capsys.readouterr()
        assert main(["anfis", "fly", "pitch", "--aircraft", ac, "--json"]) == 0
        out[ac] = json.loads(capsys.readouterr().out)["metrics"]["theta"]["overshoot_pct"]
    assert out[TWIN] > out["j3cub"] + 20.0


def test_anfis_train_records_the_chosen_aircraft(tmp_path, capsys):
    """anfis train --aircraft: the data are recorded on that aircraft under its own
    classical design (the twin's adapted gains), named in the data's provenance; a j3cub
    data file is not reused for it; --install refuses another aircraft (exit 2)."""
    from jsbcub.anfis.data import Dataset
    args = ["anfis", "train", "pitch", "--flights", "2", "--duration", "8", "--epochs", "1",
            "--no-plots", "--json"]
    for ac in ("j3cub", TWIN):
        assert main([*args, "--aircraft", ac, "--out", str(tmp_path / ac)]) == 0
    capsys.readouterr()
    data = {ac: Dataset.load(tmp_path / ac / "data" / "pitch.npz") for ac in ("j3cub", TWIN)}
    p = data[TWIN].provenance
    assert p["aircraft"] == TWIN and "aircraft" not in data["j3cub"].provenance
    assert p["teacher"]["gains_file"] == "controllers/classical_j3cub_geometry.json"
    assert data[TWIN].X.shape == data["j3cub"].X.shape
    assert float(abs(data[TWIN].Y - data["j3cub"].Y).max()) > 1e-3   # another aircraft flew
    assert main([*args, "--aircraft", TWIN, "--install"]) == 2
    assert "--install" in capsys.readouterr().err
