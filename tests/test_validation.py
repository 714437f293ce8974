"""Linear against nonlinear (thesis sec. 4.3, Appendix B) and the envelope sweep (Fig 4.3)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from jsbcub.cli import main
from jsbcub.envelope import envelope_point, sweep
from jsbcub.validation import (
    doublet,
    impulse_responses,
    lateral_pulses,
    modal_responses,
    run_doublets,
)


def test_doublet_signal_is_plus_then_minus_then_zero():
    assert [doublet(t, 1.0) for t in (0.4, 0.6, 1.2, 1.6)] == pytest.approx([0, 1, -1, 0],
                                                                          abs=1e-15)


@pytest.fixture(scope="module")
def doublets(reference):
    sim, tr, lin, _ = reference
    return run_doublets(sim, tr, lin)


def test_one_degree_doublets_match_the_linear_model_within_10_percent_nrmse(doublets):
    """NRMSE <= 10 % for u, w, q, theta (elevator) and beta, p, r, phi (aileron, rudder)."""
    for c in doublets:
        if c.amplitude_deg == pytest.approx(1.0):
            for state, e in c.error().items():
                assert e <= 0.10, f"{c.name} {state}: nrmse {e:.3f}"


def test_linear_error_grows_with_doublet_amplitude_on_the_elevator(doublets):
    """The nonlinear departure (elevator profile drag, qbar) shows up as amplitude grows."""
    u_err = {c.amplitude_deg: c.error()["u"] for c in doublets if c.surface == "elevator"}
    assert u_err[1.0] < u_err[5.0] < u_err[10.0]


def test_doublets_return_to_trim_and_stay_below_stall(doublets, reference):
    _, tr, _, _ = reference
    for c in doublets:
        assert np.all(np.isfinite(c.nonlinear))
        if c.surface == "elevator":
            # w deviation / V ~ alpha deviation: far from the 14 deg stall
            assert np.max(np.abs(c.nonlinear[:, 1])) / tr.airspeed_mps < math.radians(5)


def test_pure_phugoid_motion_matches_the_linear_model(reference):
    sim, tr, lin, ma = reference
    sp, ph = modal_responses(sim, tr, lin, ma)
    for s, e in ph.error().items():
        assert e < 0.05, (s, e)
    for s in ("w", "q", "theta"):          # u hardly moves in a short-period motion
        assert sp.error()[s] < 0.05


def test_impulse_responses_of_wind_elevator_and_throttle_match(reference):
    sim, tr, lin, _ = reference
    pairs = impulse_responses(sim, tr, lin, durations_s=(20.0,))
    assert {p.meta["input"] for p in pairs} == {"along wind u_w", "normal wind w_w",
                                                "elevator", "throttle"}
    for p in pairs:
        assert p.error()["hdot"] < 0.05, p.name


def test_lateral_pulses_match_the_linear_model(reference):
    sim, tr, lin, _ = reference
    for p in lateral_pulses(sim, tr, lin):
        for s, e in p.error().items():
            assert e < 0.05, (p.name, s, e)


def test_envelope_point_below_stall_is_reported_with_its_reason():
    p = envelope_point(7.0, 100.0)
    assert p["ok"] is False and "stall" in p["reason"]


def test_envelope_sweep_over_processes_keeps_grid_order_and_failed_points():
    pts = sweep(airspeeds=(7.0, 15.0), altitudes=(0.0, 800.0), workers=2, progress=False)
    assert [(p["airspeed_mps"], p["altitude_m"]) for p in pts] == [
        (7.0, 0.0), (15.0, 0.0), (7.0, 800.0), (15.0, 800.0)]
    assert [p["ok"] for p in pts] == [False, True, False, True]
    # thinner air at the same airspeed: lower short-period frequency (lower qbar)
    assert pts[3]["modes"]["short_period"]["wn_radps"] < pts[1]["modes"]["short_period"][
        "wn_radps"]


def test_validate_doublets_json_contract(tmp_path, capsys):
    assert main(["validate", "doublets", "--json", "--out", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["cases"]) == 36
    for c in d["cases"]:
        assert set(c) == {"surface", "amplitude_deg", "state", "nrmse"}
        assert c["surface"] in ("elevator", "aileron", "rudder")
    assert (tmp_path / "doublet_elevator.png").stat().st_size > 0       # --out exactly
    assert d["figures"] == ["doublet_elevator.png", "doublet_aileron.png",
                            "doublet_rudder.png"]
    assert json.loads((tmp_path / "summary.json").read_text())["provenance"]["git"]
