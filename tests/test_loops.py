"""The loop registry (jsbcub.loops): loops and loop families by name, so that the scenario
runner imports no controller family."""

from __future__ import annotations

import subprocess
import sys
from types import SimpleNamespace

import pytest

from jsbcub import loops
from jsbcub.autopilot import Loop, PitchAttitude
from jsbcub.errors import InputError, ScenarioError

STAND_IN = SimpleNamespace(theta_rad=0.05, airspeed_mps=15.0)


class _Probe(Loop):
    name = "probe"

    def __init__(self, k: float) -> None:
        self.k = k

    def step(self, m, refs, cmd, dt):
        cmd["elevator"] += self.k


@pytest.fixture()
def registry(monkeypatch):
    """The registry as it is, restored after the test (the anfis family loaded first: its
    module registers it once, on import)."""
    loops.loop_family("anfis")
    monkeypatch.setattr(loops, "LOOP_BUILDERS", dict(loops.LOOP_BUILDERS))
    monkeypatch.setattr(loops, "_NO_OWN_GAINS", set(loops._NO_OWN_GAINS))
    monkeypatch.setattr(loops, "_FAMILIES", dict(loops._FAMILIES))
    monkeypatch.setattr(loops, "LOOP_FAMILIES", dict(loops.LOOP_FAMILIES))
    return loops


def test_a_new_loop_is_one_registration(registry):
    @registry.register_loop("probe_hold", own_gains=False)
    def _probe(gains, tr):
        return _Probe(gains["pitch_attitude_pid"]["kp"])

    ap = registry.build_autopilot(["probe_hold", "pitch_attitude_pid"], "classical", STAND_IN)
    assert isinstance(ap.loops[0], _Probe) and isinstance(ap.loops[1], PitchAttitude)
    assert ap.loops[0].k == pytest.approx(registry.load_gains("classical")
                                          ["pitch_attitude_pid"]["kp"], rel=0, abs=0)
    registry.check_loop_names(["probe_hold"], "probe.toml")          # a known name now


def test_a_loop_that_reads_its_own_gains_is_refused_without_them(registry):
    registry.register_loop("probe_own", lambda g, tr: _Probe(g["probe_own"]["k"]))
    with pytest.raises(ScenarioError, match=r"classical\.json: loops: no gains for probe_own"):
        registry.build_autopilot(["probe_own"], "classical", STAND_IN)


def test_a_name_is_registered_once(registry):
    with pytest.raises(ValueError, match="pitch_attitude_pid"):
        registry.register_loop("pitch_attitude_pid", lambda g, tr: _Probe(0.0))
    with pytest.raises(ValueError, match="':'"):
        registry.register_loop("fam:x", lambda g, tr: _Probe(0.0))


def test_a_family_builds_its_names_and_refuses_others(registry):
    built = []

    def build(name, tr):
        built.append((name, tr.theta_rad))
        return _Probe(1.0)

    registry.LOOP_FAMILIES["probe"] = "jsbcub.nonesuch"      # registered below: not imported
    registry.register_family("probe", build, lambda: ("a", "b"), "a probe loop")
    ap = registry.build_autopilot(["probe:a", "yaw_damper"], "classical", STAND_IN)
    assert built == [("a", 0.05)] and isinstance(ap.loops[0], _Probe)
    registry.check_loop_names(["probe:b", "anfis:pitch"], "f.toml")
    with pytest.raises(InputError, match=r"loops\[1\]: unknown loop 'probe:c'; valid: .*"
                                         r"pitch_attitude_pid.*probe:<name> \(a probe loop\)"):
        registry.check_loop_names(["yaw_damper", "probe:c"], "f.toml")


def test_the_unknown_loop_message_names_the_file_the_loop_and_every_form():
    with pytest.raises(InputError) as e:
        loops.check_loop_names(["pitch_attitude_pid", "warp_drive"], "f.toml")
    msg = str(e.value)
    assert msg.startswith("f.toml: controller: loops[1]: unknown loop 'warp_drive'; valid: ")
    assert all(n in msg for n in loops.LOOP_BUILDERS)
    assert msg.endswith("or anfis:<name> (a trained ANFIS controller in controllers/anfis/)")


def test_the_scenario_runner_loads_the_anfis_family_only_when_a_scenario_names_it():
    code = """
import sys
from types import SimpleNamespace
from jsbcub.scenario import build_autopilot, parse_scenario
tr = SimpleNamespace(theta_rad=0.0, airspeed_mps=15.0)
sc = parse_scenario({"name": "x", "duration_s": 1.0,
                     "controller": {"loops": ["pitch_attitude_pid", "airspeed_hold"]}})
build_autopilot(sc.loops, sc.gains, tr)
print(any(m.startswith("jsbcub.anfis") for m in sys.modules))
parse_scenario({"name": "x", "duration_s": 1.0, "controller": {"loops": ["anfis:pitch"]}})
print("jsbcub.anfis.control" in sys.modules)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120).stdout.split()
    assert out == ["False", "True"]
