"""The chapter-5 scenarios' Monte Carlo requirements (jsbcub.montecarlo.DEFAULT_REQUIREMENTS)
and scripts/scenario_robustness.py's record: every requirement names a metric that a real
flight's sample record holds, its bound is the one controllers/classical.json states, and
the record's statistics are consistent."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import math
import re
import sys
from pathlib import Path
from typing import Any

import pytest

from jsbcub.montecarlo import DEFAULT_REQUIREMENTS, SampleRunner, _resolve_target

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location(
        "scenario_robustness", ROOT / "scripts" / "scenario_robustness.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules["scenario_robustness"] = mod
    spec.loader.exec_module(mod)
    return mod


sr = _script()


def _has_path(root: Any, path: str) -> bool:
    """The dotted key path exists (its value may be None: e.g. no settling in a short
    flight)."""
    v = root
    for part in path.split("."):
        if not isinstance(v, dict) or part not in v:
            return False
        v = v[part]
    return True


def _requirement_text(loop: str) -> str:
    return json.loads((ROOT / "controllers" / "classical.json").read_text())[
        "loops"][loop]["requirement"]


def _bound(text: str, pattern: str) -> float:
    m = re.search(pattern, text)
    assert m, f"{pattern!r} not in {text!r}"
    return float(m.group(1))


def test_every_chapter5_scenario_has_its_requirements() -> None:
    """Each scenario of the script's list is a bundled chapter-5 scenario whose Monte Carlo
    requirements are DEFAULT_REQUIREMENTS' (not the step-limit fallback)."""
    for name in sr.SCENARIOS:
        assert name in DEFAULT_REQUIREMENTS, name
        tgt, _ = _resolve_target(name, ())
        assert [r["name"] for r in tgt.requirements] == [
            r["name"] for r in DEFAULT_REQUIREMENTS[name]], name
        assert tgt.scenario.gains == "classical" and tgt.scenario.loops, name
    # the list is complete: every bundled classical-autopilot scenario but our gain
    # schedule's (schedule_*; the anfis_* fly chapter 7's controllers, dutch_roll_open none)
    from jsbcub.scenario import load_scenario
    classical = set()
    for f in (ROOT / "scripts" / "scenarios").glob("*.toml"):
        sc = load_scenario(f)
        if sc.gains == "classical" and sc.loops and not sc.name.startswith("schedule_") \
                and not any(lp.startswith("anfis") for lp in sc.loops):
            classical.add(sc.name)
    assert classical == set(sr.SCENARIOS)


@pytest.mark.parametrize("name", sr.SCENARIOS)
def test_requirement_metrics_resolve_on_a_short_real_flight(name: str) -> None:
    """A 1.5 s nominal flight of each scenario (the Monte Carlo sampler, calm air): every
    requirement's metric path exists in its record, so a misnamed metric (which would fail
    every sample) is caught here; the flight is judged on exactly these names."""
    tgt, _ = _resolve_target(name, ())
    short = dataclasses.replace(tgt, scenario=dataclasses.replace(tgt.scenario,
                                                                  duration_s=1.5))
    rec = SampleRunner(short, 1, "none", "j3cub")(0)
    assert not rec["diverged"] and not rec["failed"]
    for r in tgt.requirements:
        assert _has_path(rec["metrics"], r["metric"]), (name, r["metric"])
    assert set(rec["requirements"]) == {r["name"] for r in tgt.requirements}


def test_bounds_are_the_classical_design_requirements() -> None:
    """The limits are the requirement texts of controllers/classical.json."""
    def req(name: str, rname: str) -> dict:
        return next(r for r in DEFAULT_REQUIREMENTS[name] if r["name"] == rname)
    settle, over = r"settling(?:\s*\(2\s*%\))?\s*<=\s*([0-9.]+)\s*s", r"overshoot\s*<=\s*([0-9.]+)"
    for name, loop, sig in (("pitch_step", "pitch_attitude_pid", "theta"),
                            ("altitude_error_20", "altitude_hold", "altitude"),
                            ("altitude_throttle_20", "altitude_hold_throttle", "altitude"),
                            ("flight_path_3deg", "flight_path_hold", "gamma"),
                            ("heading_90", "heading_hold", "heading")):
        text = _requirement_text(loop)
        assert req(name, f"{sig}_settling")["max"] == pytest.approx(_bound(text, settle),
                                                                    abs=1e-12)
        assert req(name, f"{sig}_overshoot")["max"] == pytest.approx(_bound(text, over),
                                                                     abs=1e-12)
    alt_over = _bound(_requirement_text("altitude_hold"), over)
    for name in ("altitude_error_70", "altitude_error_150"):
        assert req(name, "altitude_overshoot")["max"] == pytest.approx(alt_over, abs=1e-12)
        # settling: within the flight (no limit stated for these step sizes)
        assert req(name, "altitude_settles")["max"] == pytest.approx(60.0, abs=1e-12)
    assert req("heading_90", "beta_limit")["max"] == pytest.approx(
        _bound(_requirement_text("heading_hold"), r"\|beta\|\s*<=\s*([0-9.]+)\s*deg"),
        abs=1e-12)
    assert req("altitude_throttle_20", "airspeed_within_1")["max"] == pytest.approx(
        _bound(_requirement_text("altitude_hold_throttle"),
               r"airspeed within ([0-9.]+) m/s"), abs=1e-12)
    zeta = _bound(_requirement_text("yaw_damper"), r"damping >= ([0-9.]+)")
    for rname in ("damping_r", "damping_beta"):
        assert req("dutch_roll_damper", rname)["min"] == pytest.approx(zeta, abs=1e-12)
    # the altitude hold's pitch-command limit is met by construction (the loop saturates)
    limit = json.loads((ROOT / "controllers" / "classical.json").read_text())[
        "loops"]["altitude_hold"]["gains"]["theta_limit"]
    assert math.degrees(limit) == pytest.approx(20.0, abs=0.1)


def test_max_abs_error_is_the_largest_tracking_error() -> None:
    """The sampler's airspeed.max_abs_error of the throttle altitude hold: at least the
    flight's RMS error, and from a start at the commanded airspeed (trim) it grows as the
    climb pulls the airspeed off (positive, a fraction of a m/s in 4 s)."""
    tgt, _ = _resolve_target("altitude_throttle_20", ())
    short = dataclasses.replace(tgt, scenario=dataclasses.replace(tgt.scenario,
                                                                  duration_s=4.0))
    rec = SampleRunner(short, 1, "none", "j3cub")(0)
    m = rec["metrics"]["airspeed"]
    assert m["max_abs_error"] >= m["rms_error"] > 0.0
    assert m["max_abs_error"] < 5.0


def test_record_structure_and_statistics(tmp_path: Path) -> None:
    """Two samples of two short scenarios: counts, p_meet and its interval consistent with
    the per-requirement results, the nominal flight's metrics those of
    docs/results/scenarios.json on j3cub, the output written alone and atomically."""
    d = sr.scenario_robustness(samples=2, seed=1, workers=1, aircraft=("j3cub",),
                               scenarios=("pitch_step", "flight_path_3deg"))
    ref = json.loads((ROOT / "docs" / "results" / "scenarios.json").read_text())["scenarios"]
    from jsbcub.montecarlo import _lookup
    acd = d["aircraft"]["j3cub"]
    for name, c in acd["scenarios"].items():
        assert c["samples"] == 2 and 0 <= c["diverged"] <= 2
        for v in c["requirements"].values():
            assert v["p_meet"] == pytest.approx(v["met"] / 2, abs=1e-12)
            assert v["ci95"][0] <= v["p_meet"] <= v["ci95"][1]
        assert c["all_requirements"]["p_meet"] <= min(
            v["p_meet"] for v in c["requirements"].values()) + 1e-12
        for metric, v in c["nominal"]["metrics"].items():
            assert v == pytest.approx(_lookup(ref[name], metric), rel=1e-9), (name, metric)
        assert (name in acd["fails"]["nominal"]) == (not c["nominal"]["all_requirements"])
    assert d["provenance"]["wall_s"]["flights"] == 2 * 3
    path = sr.write_record(tmp_path / "out", d)
    assert sorted(p.name for p in path.parent.iterdir()) == ["robustness_scenarios.json"]
    assert json.loads(path.read_text())["samples"] == 2
    from jsbcub import docblocks
    (tmp_path / "docs" / "results").mkdir(parents=True)
    sr.write_record(tmp_path / "docs" / "results", d)
    text = docblocks.RENDERERS["robustness_scenarios"](tmp_path)
    assert "| pitch_step |" in text and "`j3cub` fails nominally:" in text


def test_bad_arguments_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert sr.main(["--scenarios", "anfis_pitch_step", "--samples", "1"]) == 2
    assert "valid:" in capsys.readouterr().err
