"""The public API (jsbcub/__init__.py): the names a notebook imports, loaded on first use;
a flight log's conversions to python-control and pandas; the API reference (make api)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import jsbcub

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK_NAMES = {"Simulator", "trim", "linearize", "analyse_modes", "fly", "Scenario",
                  "load_scenario", "run_scenario", "Environment", "PID", "FuzzyPID",
                  "LTIFilter", "lead_lag", "washout", "FlightLog", "__version__"}


def _fresh(code: str) -> str:
    """stdout of `code` run by a fresh interpreter (nothing of jsbcub imported yet)."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True, timeout=120).stdout.strip()


def test_the_notebook_names_import_from_the_package():
    from jsbcub import Simulator, linearize, trim
    from jsbcub.linearize import LinearModel
    from jsbcub.sim import Simulator as AdapterSimulator
    assert Simulator is AdapterSimulator
    assert callable(trim) and trim.__module__ == "jsbcub.trim"
    assert callable(linearize) and linearize.__module__ == "jsbcub.linearize"
    assert LinearModel.__module__ == "jsbcub.linearize"    # the modules stay importable


def test_every_name_in_all_resolves_and_the_notebook_set_is_there():
    assert NOTEBOOK_NAMES <= set(jsbcub.__all__)
    assert len(set(jsbcub.__all__)) == len(jsbcub.__all__)
    unresolved = [n for n in jsbcub.__all__ if getattr(jsbcub, n, None) is None]
    assert unresolved == []
    with pytest.raises(AttributeError, match="no attribute 'nonesuch'"):
        jsbcub.nonesuch  # noqa: B018


def test_import_jsbcub_loads_neither_jsbsim_nor_numpy():
    out = _fresh("import sys, jsbcub; print(sorted(m for m in ('jsbsim', 'numpy', 'scipy', "
                 "'matplotlib', 'jsbcub.sim') if m in sys.modules))")
    assert out == "[]"


def test_jsbcub_help_does_not_import_jsbsim():
    out = _fresh("import sys\nfrom jsbcub.cli import main\ntry:\n    main(['--help'])\n"
                 "except SystemExit:\n    pass\nprint('jsbsim' in sys.modules)")
    assert out.splitlines()[-1] == "False"


def test_trim_and_linearize_stay_the_functions_when_their_modules_load_first():
    out = _fresh("import jsbcub.trim, jsbcub.linearize\nfrom jsbcub.trim import TrimResult\n"
                 "import jsbcub\nfrom jsbcub import trim, linearize\n"
                 "print(callable(jsbcub.trim), callable(trim), callable(linearize), "
                 "TrimResult.__name__)")
    assert out == "True True True TrimResult"


def _flight(sim, seconds: float = 1.0):
    """A short closed-loop flight from trim: a 0.05 rad pitch step, airspeed held."""
    from jsbcub import build_autopilot, fly, trim
    tr = trim(sim, airspeed=15.0, altitude=150.0)
    sim.set_state(tr.state, tr.inputs)
    sim.set_trims(tr.inputs)
    sim.set_inputs((0.0, 0.0, 0.0, 0.0))
    sim.start_flight()
    ap = build_autopilot(["pitch_attitude_pid", "airspeed_hold"], "classical", tr)
    return fly(sim, seconds, log_every=2, autopilot=ap,
               references=lambda t: {"theta": tr.theta_rad + 0.05,
                                     "airspeed": tr.airspeed_mps})


def test_a_flight_log_converts_to_a_time_response_with_its_signal_names(fresh_sim):
    from jsbcub.flight import CMD_COLUMNS
    from jsbcub.state import STATE_COLUMNS
    log = _flight(fresh_sim)
    resp = log.to_timeresponse()
    n = len(log.time_s)
    assert n == round(1.0 / fresh_sim.dt) // 2 + 1     # 1 s, every 2nd step, and t = 0
    np.testing.assert_allclose(resp.time, log.time_s, rtol=0, atol=0)
    assert list(resp.output_labels) == log.columns[1:]
    assert "ref_theta_rad" in resp.output_labels and "airspeed_mps" in resp.output_labels
    assert np.shape(resp.outputs) == (len(log.columns) - 1, n)
    for i, name in enumerate(resp.output_labels):
        np.testing.assert_allclose(resp.outputs[i], log.signal(name), rtol=0, atol=0)
    assert np.shape(resp.states) == (12, n) and list(resp.state_labels) == list(STATE_COLUMNS)
    np.testing.assert_allclose(resp.states, log.states.T, rtol=0, atol=0)
    assert np.shape(resp.inputs) == (4, n) and list(resp.input_labels) == list(CMD_COLUMNS)
    np.testing.assert_allclose(resp.inputs, log.commands.T, rtol=0, atol=0)
    assert log.units["theta_rad"] == "rad" and log.units["q_radps"] == "rad/s"
    assert log.units["airspeed_mps"] == "m/s" and log.units["thrust_n"] == "N"
    assert log.units["t_s"] == "s" and log.units["pos_throttle_frac"] == "-"
    assert set(log.units) == set(log.columns)


def test_to_dataframe_without_pandas_says_to_install_it(fresh_sim, monkeypatch):
    log = _flight(fresh_sim, 0.1)
    monkeypatch.setitem(sys.modules, "pandas", None)       # as if not installed
    with pytest.raises(ImportError, match=r"pandas.*pip install pandas"):
        log.to_dataframe()


def test_to_dataframe_with_pandas_holds_every_column(fresh_sim):
    pd = pytest.importorskip("pandas")
    log = _flight(fresh_sim, 0.1)
    df = log.to_dataframe()
    assert isinstance(df, pd.DataFrame) and list(df.columns) == log.columns
    np.testing.assert_allclose(df["theta_rad"].to_numpy(), log.signal("theta_rad"), rtol=0,
                               atol=0)
    assert df.attrs["units"]["theta_rad"] == "rad"


@pytest.mark.slow
def test_the_api_reference_builds_and_documents_the_public_names(tmp_path):
    out = tmp_path / "api"
    subprocess.run([sys.executable, str(ROOT / "scripts" / "api_reference.py"), "--out",
                    str(out)], check=True, capture_output=True, timeout=600)
    index, top = out / "index.html", out / "jsbcub.html"
    assert index.is_file() and "jsbcub.html" in index.read_text()
    text = top.read_text()
    assert all(n in text for n in ("Simulator", "run_scenario", "FlightLog", "to_timeresponse"))
    assert (out / "jsbcub" / "environment.html").is_file()      # every public module
    assert (out / "jsbcub" / "anfis" / "control.html").is_file()
    assert not list(out.rglob("_data*"))
